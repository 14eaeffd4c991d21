// hmpc run: one closed loop, summary.json + log.csv.
#include <memory>

#include "cli_common.hpp"

namespace hmpc::cli {

Command add_run_command(CLI::App& app) {
  struct Args {
    std::string robot, task = "tasks/spiral.yaml", controller = "hmpc", settings, out, backend;
    SimulatorOptions sim;
  };
  auto a = std::make_shared<Args>();
  auto* run = app.add_subcommand("run", "run one closed loop and summarise it");
  run->add_option("--robot", a->robot, "robot YAML")->required();
  run->add_option("--task", a->task, "task YAML")->capture_default_str();
  run->add_option("--controller", a->controller, "hmpc | mpc | hqp")->capture_default_str();
  run->add_option("--settings", a->settings, "controller settings YAML (overrides defaults)");
  run->add_option("--out", a->out, "directory for summary.json and log.csv");
  add_qp_backend_option(run, a->backend);
  run->add_option("--noise-q", a->sim.position_noise, "std of measured joint position noise, rad");
  run->add_option("--noise-v", a->sim.velocity_noise,
                  "std of measured joint velocity noise, rad/s");
  run->add_flag("--delay", a->sim.command_delay, "apply each command one period late");
  run->add_option("--seed", a->sim.seed, "noise seed");
  return {run, [a] {
            // Every input is read and checked before anything is written.
            const RobotModel model = RobotModel::from_file(shipped(a->robot));
            const TaskSpec spec = load_task(shipped(a->task));
            RunOptions opt;
            opt.controller = controller_kind_from_string(a->controller);
            opt.settings = settings_from(a->settings);
            opt.backend = qp_backend_from_string(a->backend);
            opt.simulator = a->sim;
            opt.simulator.validate();
            if (!a->out.empty()) check_writable_dir(a->out);
            const RunResult r = run_closed_loop(model, spec, opt);
            print_summary_line(r.summary);
            if (!a->out.empty()) write_run(r, a->out);
            return 0;
          }};
}

}  // namespace hmpc::cli
