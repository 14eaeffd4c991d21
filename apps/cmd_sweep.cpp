// hmpc sweep: random modular arms on the spiral scaled to their reach, and
// the long-run soak test (--long STEPS) of one arm on a repeated closed task.
// The runs are the library's (hmpc/eval/sweep.hpp), the files io's
// (hmpc/io/results.hpp): this parses the flags, prints and writes.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <vector>

#include "cli_common.hpp"
#include "hmpc/eval/sweep.hpp"
#include "hmpc/io/results.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"

namespace hmpc::cli {

namespace {

struct SweepArgs {
  int count = 0;
  std::vector<std::string>
      arms;  ///< --arms: only these arm indices of the seed (instead of --count)
  unsigned long long seed = 1;
  int dof_min = 4, dof_max = 7;
  std::string task, controller = "hmpc", settings, preset, out, robot = "robots/B.yaml", backend;
  long long long_steps = 0;
  bool oracle = false;            ///< classify every arm that does not complete
  bool symmetric_limits = false;  ///< +-2.75 rad on every joint instead of random limits
  double speed = 1.0;             ///< --speed of the task
  PlantArgs plant;                ///< its noise and model error seeded by `seed`
};

/// The run options of every arm (or of the long run), from the flags.
RunOptions run_options(const SweepArgs& a) {
  RunOptions opt;
  set_runner(opt, a.controller);
  opt.settings = settings_from(a.settings, a.preset);
  opt.backend = qp_backend_from_string(a.backend);
  PlantArgs plant = a.plant;
  plant.disturbances.seed = static_cast<unsigned>(a.seed);
  apply_plant_options("hmpc sweep", plant, opt);
  return opt;
}

int long_run(const SweepArgs& a) {
  const RobotModel model = load_robot(shipped_path(a.robot));
  LongRunOptions o;
  o.steps = a.long_steps;
  o.run = run_options(a);
  o.run.disturbances.seed = a.plant.disturbances.seed;  // --long keeps the plant's own seed
  check_long_run(model, o);
  // Written only once the loop is set up (its settings and margins checked).
  std::optional<OutputDir> out_dir;
  if (!a.out.empty()) {
    out_dir.emplace(a.out);
    check_outputs({out_dir->path() / "long.json"});
  }
  o.run.stop = &stop_flag();
  std::printf("long run: %s, %s, %lld steps (%.0f s simulated)\n", model.name().c_str(),
              a.controller.c_str(), o.steps, o.steps * o.run.settings.dt);
  std::fflush(stdout);
  const LongRunResult r = run_long(
      model, o, [](long long k, double rss, double median, long long violations, long long fb) {
        std::printf(
            "  step %10lld  RSS %8.0f KiB  solve median %6.1f us  violations %lld  "
            "fallbacks %lld\n",
            k, rss, median, violations, fb);
        std::fflush(stdout);
      });
  throw_if_stopped(&stop_flag());
  std::printf("RSS start %.0f KiB, after first block %.0f KiB, end %.0f KiB\n", r.rss_start,
              r.rss_blocks.empty() ? r.rss_end : r.rss_blocks.front(), r.rss_end);
  std::printf("solve median: first %lld steps %.1f us, last %lld steps %.1f us\n", r.window,
              r.first_solve_median, r.window, r.last_solve_median);
  std::printf("position error median: first %.3f mm, last %.3f mm; max %.3f mm\n",
              1e3 * r.first_error_median, 1e3 * r.last_error_median, 1e3 * r.worst_error);
  std::printf("violations %lld  fallbacks %lld  rejected %lld\n", r.violations, r.fallbacks,
              r.rejected);
  if (out_dir) write_file_atomic(out_dir->path() / "long.json", long_run_json(r), &stop_flag());
  return 0;
}

/// --arms "22,39" "7": split at commas here, not by CLI11, which reads ""
/// as 0 and drops the empty item of "1,,2".
std::vector<int> parse_indices(const std::vector<std::string>& args) {
  std::vector<int> indices;
  auto add_index = [&indices](const std::string& t) {
    int i = -1;
    const char* end = t.data() + t.size();
    const auto [last, ec] = std::from_chars(t.data(), end, i);
    if (t.empty() || ec != std::errc() || last != end || i < 0 || i >= 100000)
      throw InputError("hmpc sweep", "--arms",
                       "every index must be between 0 and 99999, got '" + t + "'");
    indices.push_back(i);
  };
  for (const std::string& arg : args) {
    std::size_t from = 0, comma;
    while ((comma = arg.find(',', from)) != std::string::npos) {
      add_index(arg.substr(from, comma - from));
      from = comma + 1;
    }
    add_index(arg.substr(from));
  }
  return indices;
}

void print_arm(const SweepArm& a) {
  const RunSummary& s = a.summary;
  const RunDiagnosis& dg = a.diagnosis;
  std::printf(
      "[%3d] dof=%d %-48s completed=%s |ep| median %.3f max %.3f mm  |eo| median "
      "%.2f deg  viol %d  fb %d  solve p99 %.0f max %.0f us\n",
      a.index, s.dof, describe_modules(a.arm.modules).c_str(), s.completed ? "yes" : "no ",
      1e3 * s.position_error[3].median, 1e3 * s.position_error[3].max,
      s.orientation_error[3].median * 180 / M_PI, s.violations.total(), s.fallbacks,
      s.solve_time_us.p99, s.solve_time_us.max);
  // Where and why the path was lost, and how smooth the commands were.
  if (!s.completed)
    std::printf(
        "      lost at t %.2f s with sigma_min(J_pos) %.3f (run min %.4f at %.2f s); worst %.1f "
        "mm at %.2f s, joint %d %.3f rad from its limit; end %.1f mm; rms jerk %.2f, jumps %d "
        "free %d forced\n",
        dg.lost_t, dg.lost_sigma_min, dg.sigma_min, dg.sigma_min_t, 1e3 * dg.worst_error,
        dg.worst_t, dg.worst_limit_joint, dg.worst_limit_distance, 1e3 * dg.end_error, dg.rms_jerk,
        dg.jumps_free, dg.jumps_forced);
  if (a.oracle) {
    const RunSummary& os = *a.oracle;
    std::printf("      oracle: completed=%s |ep| median %.3f max %.3f mm (%s, %d iterations): %s\n",
                os.completed ? "yes" : "no", 1e3 * os.position_error[3].median,
                1e3 * os.position_error[3].max, to_string(os.oracle->status), os.oracle->iterations,
                a.cls.c_str());
  }
  std::fflush(stdout);
}

void print_totals(const SweepResult& r, bool oracle) {
  std::printf(
      "\n%zu arms: completed %d, ran to end %d, joint-limit violations %lld, fallbacks %d\n",
      r.arms.size(), r.completed, r.ran_to_end, r.violations, r.fallbacks);
  if (oracle)
    std::printf("not completed: %d lost (the oracle completes them), %d infeasible (it does not)\n",
                r.lost, r.infeasible);
  const Stats &med = r.per_arm_median_error, &mx = r.per_arm_max_error, &p99 = r.per_arm_p99_us;
  std::printf("per-arm median |ep| (mm): median %.3f p95 %.3f max %.3f\n", 1e3 * med.median,
              1e3 * med.p95, 1e3 * med.max);
  std::printf("per-arm max |ep| (mm):    median %.3f p95 %.3f max %.3f\n", 1e3 * mx.median,
              1e3 * mx.p95, 1e3 * mx.max);
  std::printf("per-arm solve p99 (us):  median %.0f max %.0f; slowest steps:", p99.median, p99.max);
  for (std::size_t k = 0; k < r.slowest.size(); ++k)
    std::printf(" arm %d %.0f us%s", r.slowest[k].first, r.slowest[k].second,
                k + 1 < r.slowest.size() ? "," : "\n");
  const Stats &p99r = r.per_arm_p99_ratio, &maxr = r.per_arm_max_ratio;
  std::printf(
      "per-arm step time over its median: p99 median %.2f max %.2f; max median %.2f max %.2f; "
      "deadline misses %lld\n",
      p99r.median, p99r.max, maxr.median, maxr.max, r.deadline_misses);
}

int sweep(const SweepArgs& a) {
  SweepOptions o;
  o.seed = a.seed;
  o.indices = parse_indices(a.arms);
  if (o.indices.empty()) {
    if (a.count < 1 || a.count > 100000)
      throw InputError("hmpc sweep", "--count",
                       "must be between 1 and 100000, got " + std::to_string(a.count));
    for (int i = 0; i < a.count; ++i) o.indices.push_back(i);
  }
  o.arms.dof_min = a.dof_min;
  o.arms.dof_max = a.dof_max;
  o.arms.random_limits = !a.symmetric_limits;
  o.run = run_options(a);
  if (!a.task.empty()) o.task = at_speed("hmpc sweep", load_task(shipped_path(a.task)), a.speed);
  o.oracle = a.oracle;
  if (a.speed != 1.0 && !o.task) o.speed = a.speed;
  check_sweep(o);
  std::optional<OutputDir> out_dir;
  if (!a.out.empty()) {
    out_dir.emplace(a.out);
    check_outputs({out_dir->path() / "summary.json"});
  }
  o.run.stop = &stop_flag();
  std::printf("sweep: %zu random arms, seed %llu, %d-%d DoF, %s limits, task %s, controller %s%s\n",
              o.indices.size(), a.seed, a.dof_min, a.dof_max,
              a.symmetric_limits ? "+-2.75 rad" : "random",
              o.task ? o.task->name.c_str() : "spiral scaled to reach", a.controller.c_str(),
              a.oracle ? ", oracle on the arms it does not complete" : "");
  const SweepResult r = run_sweep(o, print_arm);
  throw_if_stopped(&stop_flag());
  print_totals(r, a.oracle);
  if (out_dir)
    write_file_atomic(out_dir->path() / "summary.json",
                      sweep_summary_json(o, r, {!a.arms.empty(), a.symmetric_limits}),
                      &stop_flag());
  return 0;
}

}  // namespace

Command add_sweep_command(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  auto* c = app.add_subcommand("sweep", "random modular arms on the spiral scaled to their reach");
  auto* count_opt = c->add_option("--count", a->count,
                                  "number of random arms (required unless --arms or --long)");
  c->add_option("--arms", a->arms,
                "instead of --count: only these arm indices, e.g. 22,39 (the same arms as in a "
                "--count sweep of the same seed)")
      ->excludes(count_opt);
  c->add_option("--seed", a->seed, "seed: the same seed gives the same arms and results")
      ->check(
          [](const std::string& v) {
            // CLI11 would wrap "-4" into a huge unsigned seed.
            return v.find('-') == std::string::npos ? std::string() : "must be >= 0, got " + v;
          },
          "non-negative integer")
      ->capture_default_str();
  c->add_option("--dof-min", a->dof_min, "fewest active modules")->capture_default_str();
  c->add_option("--dof-max", a->dof_max, "most active modules")->capture_default_str();
  c->add_option("--task", a->task, "task YAML instead of the scaled spiral");
  c->add_option("--controller", a->controller, "hmpc | mpc | hqp")->capture_default_str();
  c->add_flag("--oracle", a->oracle,
              "run the oracle (docs/oracle.md) on every arm not completed: lost if it completes, "
              "infeasible if not (kinematic plant only)");
  c->add_flag("--symmetric-limits", a->symmetric_limits,
              "+-2.75 rad on every joint instead of random asymmetric limits");
  c->add_option("--settings", a->settings, "controller settings YAML");
  add_preset_option(c, a->preset);
  add_out_option(c, a->out, "directory for summary.json (long.json with --long)");
  add_qp_backend_option(c, a->backend);
  c->add_option("--long", a->long_steps,
                "instead: a soak run of STEPS control steps of --robot on the repeated spiral");
  c->add_option("--robot", a->robot, "robot YAML of the --long run")->capture_default_str();
  add_plant_options(c, a->plant, false);
  add_speed_option(c, a->speed);
  return {c, [a] {
            if (a->long_steps != 0) return long_run(*a);
            if (a->count == 0 && a->arms.empty())
              throw InputError("hmpc sweep", "--count", "required (or --arms, or --long STEPS)");
            return sweep(*a);
          }};
}

}  // namespace hmpc::cli
