// hmpc sweep: random modular arms on the spiral scaled to their reach, and
// the long-run soak test (--long STEPS) of one arm on a repeated closed task.
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "cli_common.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/robot/random_arm.hpp"

namespace hmpc::cli {

namespace {

double rss_kib() {
  std::ifstream f("/proc/self/status");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6));
  return -1;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

/// A closed task repeated forever: the spiral, then a straight rest-to-rest
/// segment back to its start, so every period starts where the last ended.
class RepeatedTask final : public Trajectory {
 public:
  RepeatedTask(std::shared_ptr<const Trajectory> spiral, double total)
      : spiral_(std::move(spiral)), total_(total) {
    TaskSample end;
    spiral_->sample(spiral_->duration(), end);
    Waypoint a, b;
    a.p = end.p;
    back_ = make_waypoint_trajectory({a, b}, 0.05, 0.1);
    period_ = spiral_->duration() + back_->duration();
  }
  double duration() const override { return total_; }
  double period() const { return period_; }
  void sample(double t, TaskSample& out) const override {
    const double tm = std::fmod(std::clamp(t, 0.0, total_), period_);
    if (tm < spiral_->duration())
      spiral_->sample(tm, out);
    else
      back_->sample(tm - spiral_->duration(), out);
    out.phase = 0;
  }

 private:
  std::shared_ptr<const Trajectory> spiral_, back_;
  double total_, period_ = 0;
};

/// The range of `--dof-min` / `--dof-max` (active modules of a random arm).
constexpr int kMinSweepDof = 3, kMaxSweepDof = 12;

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
  PlantArgs plant;                ///< its noise and model error seeded by `seed`
};

int long_run(const SweepArgs& a) {
  if (a.long_steps < 1000 || a.long_steps > 100000000)
    throw InputError("hmpc sweep", "--long",
                     "must be between 1000 and 1e8 steps, got " + std::to_string(a.long_steps));
  const RobotModel model = RobotModel::from_file(shipped_path(a.robot));
  const ControllerKind kind = controller_kind_from_string(a.controller);
  const ControllerSettings settings = settings_from(a.settings, a.preset);
  const QpBackend backend = qp_backend_from_string(a.backend);

  const long long steps = a.long_steps;
  const double dt = settings.dt;
  TaskSpec spec;
  spec.name = "spiral_repeated";
  auto rep = std::make_shared<RepeatedTask>(make_spiral_trajectory(SpiralSpec{}),
                                            static_cast<double>(steps + 1) * dt);
  spec.path = rep;
  TaskPhase ph;
  ph.t_end = rep->duration();
  ph.t_motion_end = ph.t_end;
  spec.phases = {ph};

  const int nv = model.nv();
  RunOptions opt;
  opt.controller = kind;
  opt.settings = settings;
  opt.backend = backend;
  apply_plant_options("hmpc sweep", a.plant, opt);
  ClosedLoop loop(model, spec, opt);
  const LoopStep& st = loop.last();
  // Written only once the loop is set up (its settings and margins checked).
  std::optional<OutputDir> out_dir;
  if (!a.out.empty()) {
    out_dir.emplace(a.out);
    check_outputs({out_dir->path() / "long.json"});
  }

  // Per-step records, allocated and touched before the first RSS reading.
  std::vector<float> solve_us(static_cast<size_t>(steps), 0.f),
      err(static_cast<size_t>(steps), 0.f);
  const long long block = std::max<long long>(steps / 10, 1);
  std::vector<double> rss_at;  // after each block
  const double rss_start = rss_kib();
  const auto& L = model.limits();
  long long violations = 0, fallbacks = 0, rejected = 0;
  double worst_err = 0;
  std::printf("long run: %s, %s, %lld steps (%.0f s simulated, task period %.1f s)\n",
              model.name().c_str(), to_string(kind), steps, steps * dt, rep->period());
  std::fflush(stdout);
  long long k = 0;
  for (; k < steps; ++k) {
    throw_if_stopped(&stop_flag());
    const bool go_on = loop.step();
    const ControlOutput& out = st.out;
    if (out.status == ControlStatus::RejectedState) {
      ++rejected;
      break;
    }
    if (out.status == ControlStatus::Fallback) ++fallbacks;
    for (int j = 0; j < nv; ++j) {
      const double q = st.q[j], v = st.v[j], acc = out.qddot[j];
      if (q > L.q_max[j] + 1e-6 || q < L.q_min[j] - 1e-6 || std::abs(v) > L.v_max[j] + 1e-6 ||
          std::abs(acc) > L.a_max[j] + 1e-6)
        ++violations;
    }
    const double e = st.ep.norm();
    worst_err = std::max(worst_err, e);
    solve_us[k] = static_cast<float>(st.solve_us);
    err[k] = static_cast<float>(e);
    if (!go_on) {
      ++k;
      break;
    }
    if ((k + 1) % block == 0) {
      rss_at.push_back(rss_kib());
      std::vector<double> b(solve_us.begin() + (k + 1 - block), solve_us.begin() + k + 1);
      std::printf(
          "  step %10lld  RSS %8.0f KiB  solve median %6.1f us  violations %lld  "
          "fallbacks %lld\n",
          k + 1, rss_at.back(), median_of(b), violations, fallbacks);
      std::fflush(stdout);
    }
  }
  const double rss_end = rss_kib();
  const long long w = std::min<long long>(100000, std::max<long long>(k / 10, 1));
  auto window = [&](const std::vector<float>& v, long long from) {
    return std::vector<double>(v.begin() + from, v.begin() + from + w);
  };
  const double first_med = median_of(window(solve_us, 0)),
               last_med = median_of(window(solve_us, k - w));
  const double first_err = median_of(window(err, 0)), last_err = median_of(window(err, k - w));
  std::printf("RSS start %.0f KiB, after first block %.0f KiB, end %.0f KiB\n", rss_start,
              rss_at.empty() ? rss_end : rss_at.front(), rss_end);
  std::printf("solve median: first %lld steps %.1f us, last %lld steps %.1f us\n", w, first_med, w,
              last_med);
  std::printf("position error median: first %.3f mm, last %.3f mm; max %.3f mm\n", 1e3 * first_err,
              1e3 * last_err, 1e3 * worst_err);
  std::printf("violations %lld  fallbacks %lld  rejected %lld\n", violations, fallbacks, rejected);
  if (out_dir) {
    nlohmann::json j = {{"robot", model.name()},
                        {"controller", to_string(kind)},
                        {"plant", to_string(opt.plant)},
                        {"servo", servo_name(opt.plant, opt.servo)},
                        {"steps", k},
                        {"dt", dt},
                        {"task_period_s", rep->period()},
                        {"rss_kib", {{"start", rss_start}, {"blocks", rss_at}, {"end", rss_end}}},
                        {"window", w},
                        {"solve_median_us", {{"first", first_med}, {"last", last_med}}},
                        {"position_error_median_m", {{"first", first_err}, {"last", last_err}}},
                        {"position_error_max_m", worst_err},
                        {"joint_limit_violations", violations},
                        {"fallbacks", fallbacks},
                        {"rejected", rejected}};
    write_file_atomic(out_dir->path() / "long.json", j.dump(2) + "\n", &stop_flag());
  }
  return 0;
}

nlohmann::json stats3(const Stats& s) {
  return {{"median", s.median}, {"p95", s.p95}, {"max", s.max}};
}

int sweep(const SweepArgs& a) {
  // Arm i depends only on (seed, i), so --arms re-runs chosen arms of a
  // --count sweep exactly.
  // The indices are parsed and split at commas here, not by CLI11, which
  // reads "" as 0 and drops the empty item of "1,,2".
  std::vector<int> indices;
  auto add_index = [&indices](const std::string& t) {
    int i = -1;
    const char* end = t.data() + t.size();
    const auto [last, ec] = std::from_chars(t.data(), end, i);
    if (t.empty() || ec != std::errc() || last != end || i < 0 || i >= 100000)
      throw InputError("hmpc sweep", "--arms",
                       "every index must be between 0 and 99999, got '" + t + "'");
    if (std::find(indices.begin(), indices.end(), i) != indices.end())
      throw InputError("hmpc sweep", "--arms", "index " + t + " is given twice");
    indices.push_back(i);
  };
  for (const std::string& arg : a.arms) {
    std::size_t from = 0, comma;
    while ((comma = arg.find(',', from)) != std::string::npos) {
      add_index(arg.substr(from, comma - from));
      from = comma + 1;
    }
    add_index(arg.substr(from));
  }
  if (indices.empty()) {
    if (a.count < 1 || a.count > 100000)
      throw InputError("hmpc sweep", "--count",
                       "must be between 1 and 100000, got " + std::to_string(a.count));
    for (int i = 0; i < a.count; ++i) indices.push_back(i);
  }
  const int count = static_cast<int>(indices.size());
  // Fewer than 3 joints cannot move the end effector along 3 position
  // directions: no random arm has a non-singular home to start from.
  if (a.dof_min < kMinSweepDof || a.dof_min > kMaxSweepDof)
    throw InputError("hmpc sweep", "--dof-min",
                     "must be between 3 and 12 (the position task needs 3 joints), got " +
                         std::to_string(a.dof_min));
  if (a.dof_max < a.dof_min || a.dof_max > kMaxSweepDof)
    throw InputError("hmpc sweep", "--dof-max",
                     "must be between --dof-min (" + std::to_string(a.dof_min) + ") and 12, got " +
                         std::to_string(a.dof_max));
  RunOptions opt;
  opt.controller = controller_kind_from_string(a.controller);
  opt.settings = settings_from(a.settings, a.preset);
  opt.backend = qp_backend_from_string(a.backend);
  {
    PlantArgs plant = a.plant;
    plant.disturbances.seed = static_cast<unsigned>(a.seed);
    apply_plant_options("hmpc sweep", plant, opt);
  }
  std::optional<TaskSpec> task;
  if (!a.task.empty()) {
    task = load_task(shipped_path(a.task));
    run_step_count(*task, opt);
  }
  RandomArmOptions ro;
  ro.dof_min = a.dof_min;
  ro.dof_max = a.dof_max;
  ro.random_limits = !a.symmetric_limits;
  RunOptions oracle_opt = opt;
  oracle_opt.controller = ControllerKind::Oracle;
  {
    // The first arm's setup (settings, margins, plant) is checked before
    // anything is written: the others share its options.
    const RandomArm first = make_random_arm(a.seed, static_cast<std::uint64_t>(indices[0]), ro,
                                            "arm_" + std::to_string(indices[0]));
    const TaskSpec t0 = task ? *task : make_spiral_task_for_reach(first.model.reach());
    check_run(first.model, t0, opt);
    if (a.oracle) {
      if (opt.controller == ControllerKind::Oracle)
        throw InputError("hmpc sweep", "--oracle",
                         "classifies a controller's arms: give --controller hmpc, mpc or hqp");
      try {
        check_run(first.model, t0, oracle_opt);
      } catch (const std::invalid_argument& e) {
        throw InputError("hmpc sweep", "--oracle", e.what());
      }
    }
  }
  std::optional<OutputDir> out_dir;
  if (!a.out.empty()) {
    out_dir.emplace(a.out);
    check_outputs({out_dir->path() / "summary.json"});
  }
  opt.stop = &stop_flag();

  oracle_opt.stop = opt.stop;
  std::printf("sweep: %d random arms, seed %llu, %d-%d DoF, %s limits, task %s, controller %s%s\n",
              count, a.seed, a.dof_min, a.dof_max, a.symmetric_limits ? "+-2.75 rad" : "random",
              task ? task->name.c_str() : "spiral scaled to reach", a.controller.c_str(),
              a.oracle ? ", oracle on the arms it does not complete" : "");
  int lost = 0, infeasible = 0;
  nlohmann::json arms = nlohmann::json::array(), timing = nlohmann::json::array();
  int completed = 0, ran_to_end = 0, fallbacks = 0;
  long long violations = 0;
  std::array<int, static_cast<int>(FallbackReason::Count)> reasons{};
  std::vector<double> med_err, max_err, p99_us, max_us;
  struct Slow {
    double us;
    int arm;
  };
  std::vector<Slow> slow;
  for (const int i : indices) {
    const std::string name = "arm_" + std::to_string(i);
    const RandomArm arm = make_random_arm(a.seed, static_cast<std::uint64_t>(i), ro, name);
    const TaskSpec spec = task ? *task : make_spiral_task_for_reach(arm.model.reach());
    const RunResult r = run_closed_loop(arm.model, spec, opt);
    throw_if_stopped(&stop_flag());
    const RunSummary& s = r.summary;
    completed += s.completed;
    ran_to_end += s.ran_to_end;
    fallbacks += s.fallbacks;
    violations += s.violations.total();
    for (size_t k = 0; k < reasons.size(); ++k) reasons[k] += s.fallback_reasons[k];
    med_err.push_back(s.position_error[3].median);
    max_err.push_back(s.position_error[3].max);
    p99_us.push_back(s.solve_time_us.p99);
    max_us.push_back(s.solve_time_us.max);
    slow.push_back({s.solve_time_us.max, i});
    const std::string desc = describe_modules(arm.modules);
    std::printf(
        "[%3d] dof=%d %-48s completed=%s |ep| median %.3f max %.3f mm  |eo| median "
        "%.2f deg  viol %d  fb %d  solve p99 %.0f max %.0f us\n",
        i, s.dof, desc.c_str(), s.completed ? "yes" : "no ", 1e3 * s.position_error[3].median,
        1e3 * s.position_error[3].max, s.orientation_error[3].median * 180 / M_PI,
        s.violations.total(), s.fallbacks, s.solve_time_us.p99, s.solve_time_us.max);
    // Where and why the path was lost, and how smooth the commands were
    // (docs/results.md, the arms that do not complete).
    const RunDiagnosis dg = diagnose_run(arm.model, r, opt.completion_position_tolerance);
    if (!s.completed)
      std::printf(
          "      lost at t %.2f s with sigma_min(J_pos) %.3f (run min %.4f at %.2f s); worst %.1f "
          "mm "
          "at %.2f s, joint %d %.3f rad from its limit; end %.1f mm; rms jerk %.2f, jumps "
          "%d free %d forced\n",
          dg.lost_t, dg.lost_sigma_min, dg.sigma_min, dg.sigma_min_t, 1e3 * dg.worst_error,
          dg.worst_t, dg.worst_limit_joint, dg.worst_limit_distance, 1e3 * dg.end_error,
          dg.rms_jerk, dg.jumps_free, dg.jumps_forced);
    std::fflush(stdout);
    nlohmann::json diag = {{"rms_jerk", dg.rms_jerk},
                           {"jumps_free", dg.jumps_free},
                           {"jumps_forced", dg.jumps_forced},
                           {"sigma_min", dg.sigma_min},
                           {"sigma_min_t", dg.sigma_min_t},
                           {"worst_error_m", dg.worst_error},
                           {"worst_t", dg.worst_t},
                           {"worst_limit_joint", dg.worst_limit_joint},
                           {"worst_limit_distance", dg.worst_limit_distance},
                           {"end_error_m", dg.end_error}};
    if (dg.lost_step >= 0) {
      diag["lost_t"] = dg.lost_t;
      diag["lost_sigma_min"] = dg.lost_sigma_min;
    }
    nlohmann::json fr = nlohmann::json::object();
    for (int k = 1; k < static_cast<int>(FallbackReason::Count); ++k)
      if (s.fallback_reasons[k] > 0)
        fr[to_string(static_cast<FallbackReason>(k))] = s.fallback_reasons[k];
    // --oracle: an arm the controller does not complete is "lost" when the
    // oracle completes it (a better controller could have), "infeasible"
    // when the oracle fails too (docs/oracle.md).
    nlohmann::json oracle_json = nullptr;
    std::string cls = s.completed ? "completed" : "not_completed";
    if (a.oracle && !s.completed) {
      const RunResult o = run_closed_loop(arm.model, spec, oracle_opt);
      throw_if_stopped(&stop_flag());
      const RunSummary& os = o.summary;
      cls = os.completed ? "lost" : "infeasible";
      (os.completed ? lost : infeasible) += 1;
      oracle_json = {{"completed", os.completed},
                     {"position_m", stats3(os.position_error[3])},
                     {"status", to_string(os.oracle->status)},
                     {"iterations", os.oracle->iterations},
                     {"joint_limit_violations", os.violations.total()}};
      std::printf(
          "      oracle: completed=%s |ep| median %.3f max %.3f mm (%s, %d iterations): %s\n",
          os.completed ? "yes" : "no", 1e3 * os.position_error[3].median,
          1e3 * os.position_error[3].max, to_string(os.oracle->status), os.oracle->iterations,
          cls.c_str());
      std::fflush(stdout);
    }
    nlohmann::json plim = nlohmann::json::array();
    for (const auto& l : arm.position_limits) plim.push_back({l[0], l[1]});
    arms.push_back(
        {{"index", i},
         {"name", name},
         {"modules", desc},
         {"modules_yaml", modules_to_yaml(arm.modules)},
         {"dof", s.dof},
         {"home", std::vector<double>(arm.home.data(), arm.home.data() + arm.home.size())},
         {"reach_m", arm.model.reach()},
         {"sigma_min_home", arm.sigma_min},
         {"position_limits", plim},
         {"completed", s.completed},
         {"class", cls},
         {"oracle", oracle_json},
         {"ran_to_end", s.ran_to_end},
         {"errors",
          {{"position_m", stats3(s.position_error[3])},
           {"orientation_rad", stats3(s.orientation_error[3])}}},
         {"joint_limit_violations", s.violations.total()},
         {"fallbacks", s.fallbacks},
         {"fallback_reasons", fr},
         {"peak", {{"qdot", s.peak_qdot}, {"qddot", s.peak_qddot}, {"jerk", s.peak_jerk}}},
         {"diagnosis", diag}});
    // Wall-clock figures are kept apart: everything else is reproducible from the seed.
    timing.push_back({{"index", i},
                      {"solve_time_us",
                       {{"median", s.solve_time_us.median},
                        {"p99", s.solve_time_us.p99},
                        {"max", s.solve_time_us.max}}}});
  }
  std::sort(slow.begin(), slow.end(), [](const Slow& x, const Slow& y) { return x.us > y.us; });
  const Stats med = compute_stats(med_err), mx = compute_stats(max_err),
              p99 = compute_stats(p99_us), smax = compute_stats(max_us);
  nlohmann::json fr = nlohmann::json::object();
  for (int k = 1; k < static_cast<int>(FallbackReason::Count); ++k)
    if (reasons[k] > 0) fr[to_string(static_cast<FallbackReason>(k))] = reasons[k];
  std::printf("\n%d arms: completed %d, ran to end %d, joint-limit violations %lld, fallbacks %d\n",
              count, completed, ran_to_end, violations, fallbacks);
  if (a.oracle)
    std::printf("not completed: %d lost (the oracle completes them), %d infeasible (it does not)\n",
                lost, infeasible);
  std::printf("per-arm median |ep| (mm): median %.3f p95 %.3f max %.3f\n", 1e3 * med.median,
              1e3 * med.p95, 1e3 * med.max);
  std::printf("per-arm max |ep| (mm):    median %.3f p95 %.3f max %.3f\n", 1e3 * mx.median,
              1e3 * mx.p95, 1e3 * mx.max);
  std::printf("per-arm solve p99 (us):  median %.0f max %.0f; slowest steps:", p99.median, p99.max);
  nlohmann::json slowest = nlohmann::json::array();
  for (size_t k = 0; k < std::min<size_t>(5, slow.size()); ++k) {
    std::printf(" arm %d %.0f us%s", slow[k].arm, slow[k].us,
                k + 1 < std::min<size_t>(5, slow.size()) ? "," : "\n");
    slowest.push_back({{"index", slow[k].arm}, {"max_us", slow[k].us}});
  }
  if (out_dir) {
    nlohmann::json j = {
        {"count", count},
        {"indices", a.arms.empty() ? nlohmann::json(nullptr) : nlohmann::json(indices)},
        {"seed", a.seed},
        {"dof_min", a.dof_min},
        {"dof_max", a.dof_max},
        {"task", task ? task->name : "spiral_scaled"},
        {"controller", a.controller},
        {"plant", to_string(opt.plant)},
        {"servo", servo_name(opt.plant, opt.servo)},
        {"disturbances",
         nlohmann::json::parse(disturbances_json(opt.disturbances, opt.inform_controller))},
        {"limits", a.symmetric_limits ? "symmetric" : "random"},
        {"completed", completed},
        {"ran_to_end", ran_to_end},
        {"joint_limit_violations", violations},
        {"fallbacks", fallbacks},
        {"fallback_reasons", fr},
        {"position_error_m", {{"per_arm_median", stats3(med)}, {"per_arm_max", stats3(mx)}}},
        {"arms", arms},
        {"classes",
         a.oracle
             ? nlohmann::json{{"completed", completed}, {"lost", lost}, {"infeasible", infeasible}}
             : nlohmann::json(nullptr)},
        {"timing",
         {{"per_arm_p99_us", stats3(p99)},
          {"per_arm_max_us", stats3(smax)},
          {"slowest", slowest},
          {"arms", timing}}},
    };
    write_file_atomic(out_dir->path() / "summary.json", j.dump(2) + "\n", &stop_flag());
  }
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
  return {c, [a] {
            if (a->long_steps != 0) return long_run(*a);
            if (a->count == 0 && a->arms.empty())
              throw InputError("hmpc sweep", "--count", "required (or --arms, or --long STEPS)");
            return sweep(*a);
          }};
}

}  // namespace hmpc::cli
