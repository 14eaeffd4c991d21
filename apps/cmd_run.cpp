// hmpc run: one closed loop, log.csv + summary.json.
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"

namespace hmpc::cli {

Command add_run_command(CLI::App& app) {
  struct Args {
    std::string robot, task = "tasks/spiral.yaml", controller = "hmpc", settings, preset, out,
                       backend;
    PlantArgs plant;
    double speed = 1.0;
  };
  auto a = std::make_shared<Args>();
  auto* run = app.add_subcommand("run", "run one closed loop and summarise it");
  run->add_option("--robot", a->robot, "robot YAML")->required();
  run->add_option("--task", a->task, "task YAML")->capture_default_str();
  run->add_option("--controller", a->controller,
                  "hmpc | mpc | hqp | oracle (the offline bound, docs/oracle.md)")
      ->capture_default_str();
  run->add_option("--settings", a->settings, "controller settings YAML (overrides defaults)");
  add_preset_option(run, a->preset);
  add_out_option(run, a->out, "directory for summary.json and log.csv");
  add_qp_backend_option(run, a->backend);
  add_plant_options(run, a->plant);
  add_speed_option(run, a->speed);
  return {run, [a] {
            // Every input is read and checked before anything is written.
            const RobotModel model = load_robot(shipped_path(a->robot));
            const TaskSpec spec = at_speed("hmpc run", load_task(shipped_path(a->task)), a->speed);
            RunOptions opt;
            set_runner(opt, a->controller);
            opt.settings = settings_from(a->settings, a->preset);
            opt.backend = qp_backend_from_string(a->backend);
            apply_plant_options("hmpc run", a->plant, opt);
            check_run(model, spec, opt);
            std::optional<OutputDir> out;
            if (!a->out.empty()) {
              out.emplace(a->out);
              check_outputs({out->path() / "summary.json", out->path() / "log.csv"});
            }
            opt.stop = &stop_flag();
            const RunResult r = run_closed_loop(model, spec, opt);
            throw_if_stopped(&stop_flag());
            print_summary_line(r.summary);
            if (out) write_run(r, out->path(), &stop_flag());
            return 0;
          }};
}

}  // namespace hmpc::cli
