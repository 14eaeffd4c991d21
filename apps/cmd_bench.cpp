// hmpc bench: per-step solve time of every controller on the user's arm,
// from real closed-loop runs (the same numbers as bench/, without Google
// Benchmark), plus hmpc with qpOASES re-initialised at every step.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/kinematics.hpp"

namespace hmpc::cli {
namespace {

/// hmpc with qp_hot_start = false (every QP a cold qpOASES init()),
/// stepped on every `stride`-th measured state of hmpc's own closed loop, as
/// an observer of that loop (RunOptions::observer). A re-initialised solver
/// keeps nothing between steps, so its step time depends on the state alone
/// and a subsample of the states measures it (it computes the same optimum,
/// so its own loop would visit the same states).
class ReinitTimer {
 public:
  ReinitTimer(const RobotModel& model, const TaskSpec& task, const ControllerSettings& base,
              int stride)
      : stride_(stride), reference_(home_anchored_reference(model, task)) {
    ControllerSettings s = base;
    s.qp.hot_start = false;
    // qpOASES whatever --qp-backend says: the naive baseline, a cold init()
    // for every QP.
    controller_ = make_controller(ControllerKind::Hmpc, model, s, QpBackend::QpOases);
    out_.qddot = Vector::Zero(model.nv());
  }
  void operator()(const LoopStep& st) {
    if (st.k % stride_ != 0) return;
    const auto t0 = std::chrono::steady_clock::now();
    controller_->step(st.t, st.measured_q, st.measured_v, reference_, out_);
    const auto t1 = std::chrono::steady_clock::now();
    fallbacks_ += out_.status != ControlStatus::Ok;
    us_.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  Stats stats() const { return compute_stats(us_); }
  int fallbacks() const { return fallbacks_; }

 private:
  int stride_;
  TaskReference reference_;
  std::unique_ptr<Controller> controller_;
  ControlOutput out_;
  std::vector<double> us_;
  int fallbacks_ = 0;
};

/// --json FILE, checked before the runs: its directory must exist and take
/// a file (a temporary one is created and removed). InputError otherwise.
void check_json_target(const std::string& file) {
  std::error_code ec;
  const fs::path target(file);
  check_output_file(target, "--json");
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) throw InputError(file, "--json", "directory does not exist");
  if (fs::is_directory(target, ec)) throw InputError(file, "--json", "is a directory, not a file");
  try {
    AtomicFile probe(target);
  } catch (const WriteError& e) {
    throw InputError(file, "--json", std::string("cannot be written: ") + e.what());
  }
}

/// One controller's row of the table (printed) and its JSON: median, p99,
/// p99.9 and max of the step's wall time (us), steps, fallbacks, deadline
/// misses.
nlohmann::ordered_json print_row(const std::string& name, const Stats& st, int fallbacks,
                                 int misses) {
  std::printf("%-12s %7d %10.1f %10.1f %10.1f %10.1f %10d %9d\n", name.c_str(), st.count, st.median,
              st.p99, st.p999, st.max, fallbacks, misses);
  std::fflush(stdout);
  return {{"median_us", st.median},   {"p99_us", st.p99},  {"p999_us", st.p999},
          {"max_us", st.max},         {"steps", st.count}, {"fallbacks", fallbacks},
          {"deadline_misses", misses}};
}

/// Each stage of Controller::step (StepTimings): its median printed and
/// returned ({"<stage>_us": median}), its median, p99, p99.9 and max (us)
/// into `tails` ({"<stage>": {...}}).
nlohmann::ordered_json print_stage_row(const std::string& name, const RunSummary& s,
                                       nlohmann::ordered_json& tails) {
  std::printf("%-12s", name.c_str());
  nlohmann::ordered_json j;
  for (std::size_t i = 0; i < kStageNames.size(); ++i) {
    const Stats& st = s.stage_time_us[i];
    std::printf(" %13.1f", st.median);
    j[std::string(kStageNames[i]) + "_us"] = st.median;
    tails[kStageNames[i]] = {
        {"median_us", st.median}, {"p99_us", st.p99}, {"p999_us", st.p999}, {"max_us", st.max}};
  }
  std::printf("\n");
  return j;
}

}  // namespace

Command add_bench_command(CLI::App& app) {
  struct Args {
    std::string robot = "robots/D.yaml", task = "tasks/spiral.yaml", settings, preset, json,
                backend;
    int reinit_stride = 10;
    double speed = 1.0;
    PlantArgs plant;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "bench", "per-step solve time (median, p99, max) of hmpc, mpc, hqp and hmpc re-initialised");
  cmd->add_option("--robot", a->robot, "robot YAML")->capture_default_str();
  cmd->add_option("--task", a->task, "task YAML")->capture_default_str();
  cmd->add_option("--settings", a->settings, "controller settings YAML (overrides defaults)");
  add_preset_option(cmd, a->preset);
  add_out_option(cmd, a->json, "write the table as JSON to this file", "--json");
  add_qp_backend_option(cmd, a->backend);
  add_speed_option(cmd, a->speed);
  cmd->add_option("--reinit-stride", a->reinit_stride,
                  "hmpc_reinit is timed on every k-th state of hmpc's loop")
      ->capture_default_str();
  add_plant_options(cmd, a->plant);
  return {
      cmd, [a] {
        const RobotModel model = load_robot(shipped_path(a->robot));
        const TaskSpec spec = at_speed("hmpc bench", load_task(shipped_path(a->task)), a->speed);
        const ControllerSettings settings = settings_from(a->settings, a->preset);
        const QpBackend backend = qp_backend_from_string(a->backend);
        if (a->reinit_stride < 1) throw InputError("", "--reinit-stride", "must be >= 1");
        // Every run on the plant of the flags.
        RunOptions base;
        apply_plant_options("hmpc bench", a->plant, base);
        {
          RunOptions o = base;
          o.settings = settings;
          check_run(model, spec, o);
        }
        if (!a->json.empty()) check_json_target(a->json);
        std::printf(
            "%s (%d dof), task %s, dt %g s, N_h %d, N_l %d, QP %s, %s plant (servo %s): per-step "
            "solve time, us\n",
            model.name().c_str(), model.nv(), spec.name.c_str(), settings.dt, settings.N_h,
            settings.N_l, to_string(backend), to_string(base.plant),
            servo_name(base.plant, base.servo));
        std::printf("%-12s %7s %10s %10s %10s %10s %10s %9s\n", "controller", "steps", "median",
                    "p99", "p99.9", "max", "fallbacks", "misses");
        nlohmann::ordered_json results;
        nlohmann::ordered_json stage_results, stage_tails;
        auto row = [&](const std::string& name, const Stats& st, int fallbacks, int misses) {
          results[name] = print_row(name, st, fallbacks, misses);
        };
        auto stage_row = [&](const std::string& name, const RunSummary& s) {
          stage_results[name] = print_stage_row(name, s, stage_tails[name]);
        };
        std::vector<std::pair<std::string, RunSummary>> staged;
        auto reinit = std::make_shared<ReinitTimer>(model, spec, settings, a->reinit_stride);
        for (ControllerKind kind :
             {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp}) {
          RunOptions opt = base;
          opt.controller = kind;
          opt.settings = settings;
          opt.backend = backend;
          opt.stop = &stop_flag();
          if (kind == ControllerKind::Hmpc)
            opt.observer = [reinit](const LoopStep& st) { (*reinit)(st); };
          const RunResult r = run_closed_loop(model, spec, opt);
          throw_if_stopped(&stop_flag());
          row(to_string(kind), r.summary.solve_time_us, r.summary.fallbacks,
              r.summary.deadline_misses);
          staged.emplace_back(to_string(kind), r.summary);
        }
        // Side by side: hmpc with each other backend, hot-started, same task.
        for (QpBackend other :
             {QpBackend::DualActiveSet, QpBackend::QpOases, QpBackend::ProxSuite}) {
          if (other == backend) continue;
          RunOptions opt = base;
          opt.settings = settings;
          opt.backend = other;
          opt.stop = &stop_flag();
          const RunResult r = run_closed_loop(model, spec, opt);
          throw_if_stopped(&stop_flag());
          row(std::string("hmpc_") + to_string(other), r.summary.solve_time_us, r.summary.fallbacks,
              r.summary.deadline_misses);
        }
        row("hmpc_reinit", reinit->stats(), reinit->fallbacks(), 0);
        std::printf("\nmedian time per stage of the step, us\n%-12s", "controller");
        for (const char* n : kStageNames) std::printf(" %13s", n);
        std::printf("\n");
        for (const auto& [name, s] : staged) stage_row(name, s);
        if (!a->json.empty()) {
          nlohmann::ordered_json j = {{"robot", model.name()},
                                      {"dof", model.nv()},
                                      {"task", spec.name},
                                      {"qp_backend", to_string(backend)},
                                      {"plant", to_string(base.plant)},
                                      {"servo", servo_name(base.plant, base.servo)},
                                      {"reinit_stride", a->reinit_stride},
                                      {"results", results},
                                      {"stage_median_us", stage_results},
                                      {"stage_us", stage_tails}};
          write_file_atomic(a->json, j.dump(2) + "\n", &stop_flag());
        }
        return 0;
      }};
}

}  // namespace hmpc::cli
