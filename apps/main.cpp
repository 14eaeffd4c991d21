// hmpc command-line front end. Thin: every subcommand parses its flags,
// validates all inputs before writing anything, and calls the library.
// Exit status: 0 ran, 2 bad input (message names file and field), 1 internal error.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "hmpc/control/controller.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/task/trajectory.hpp"

namespace fs = std::filesystem;
using namespace hmpc;

namespace {

/// A shipped file (robots/..., tasks/..., python/...): as given when it
/// exists, else relative to the source tree.
fs::path shipped(const fs::path& p) {
  if (fs::exists(p) || p.is_absolute()) return p;
  const fs::path alt = fs::path(HMPC_SOURCE_DIR) / p;
  return fs::exists(alt) ? alt : p;
}

/// Fail with InputError unless `dir` can be created and written.
void check_writable_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path probe = dir / ".hmpc_write_probe";
  std::ofstream f(probe);
  if (ec || !f) throw InputError(dir.string(), "--out", "output directory cannot be written");
  f.close();
  fs::remove(probe, ec);
}

ControllerSettings settings_from(const std::string& file) {
  return file.empty() ? ControllerSettings{} : load_controller_settings(shipped(file));
}

void print_summary_line(const RunSummary& s) {
  std::printf("%-10s %-5s %-12s dof=%d steps=%d completed=%s  |ep| median %.3f mm p75 %.3f max %.3f"
              "  |eo| median %.2f deg  violations %d  fallbacks %d  solve median %.0f us p99 %.0f\n",
              s.robot.c_str(), s.controller.c_str(), s.task.c_str(), s.dof, s.steps,
              s.completed ? "yes" : "no", 1e3 * s.position_error[3].median,
              1e3 * s.position_error[3].p75, 1e3 * s.position_error[3].max,
              s.orientation_error[3].median * 180 / M_PI, s.violations.total(), s.fallbacks,
              s.solve_time_us.median, s.solve_time_us.p99);
  std::fflush(stdout);
}

int cmd_run(const std::string& robot, const std::string& task, const std::string& controller,
            const std::string& settings_file, const std::string& out, const SimulatorOptions& sim) {
  RobotModel model = RobotModel::from_file(shipped(robot));
  TaskSpec spec = load_task(shipped(task));
  RunOptions opt;
  opt.controller = controller_kind_from_string(controller);
  opt.settings = settings_from(settings_file);
  opt.simulator = sim;
  opt.simulator.validate();
  if (!out.empty()) check_writable_dir(out);
  RunResult r = run_closed_loop(model, spec, opt);
  print_summary_line(r.summary);
  if (!out.empty()) write_run(r, out);
  return 0;
}

int cmd_compare(std::vector<std::string> robots, const std::string& task,
                std::vector<std::string> controllers, const std::string& settings_file,
                const std::string& out, bool report) {
  if (robots.empty())
    for (const char* r : {"A", "B", "C", "D", "E"}) robots.push_back(std::string("robots/") + r + ".yaml");
  if (controllers.empty()) controllers = {"hmpc", "mpc", "hqp"};
  // Validate every input before the first run writes anything.
  std::vector<RobotModel> models;
  for (const auto& r : robots) models.push_back(RobotModel::from_file(shipped(r)));
  const TaskSpec spec = load_task(shipped(task));
  std::vector<ControllerKind> kinds;
  for (const auto& c : controllers) kinds.push_back(controller_kind_from_string(c));
  RunOptions opt;
  opt.settings = settings_from(settings_file);
  check_writable_dir(out);

  nlohmann::json all = {{"task", spec.name}, {"robots", nlohmann::json::array()},
                        {"controllers", controllers}, {"runs", nlohmann::json::array()}};
  for (const auto& m : models) all["robots"].push_back(m.name());
  std::printf("%zu robots x %zu controllers on task '%s'\n", models.size(), kinds.size(),
              spec.name.c_str());
  for (const auto& m : models)
    for (auto kind : kinds) {
      opt.controller = kind;
      RunResult r = run_closed_loop(m, spec, opt);
      const std::string sub = m.name() + "/" + to_string(kind);
      write_run(r, fs::path(out) / sub);
      print_summary_line(r.summary);
      all["runs"].push_back({{"robot", m.name()},
                             {"controller", to_string(kind)},
                             {"dir", sub},
                             {"summary", nlohmann::json::parse(summary_json(r.summary))}});
    }
  std::ofstream(fs::path(out) / "summary.json") << all.dump(2) << "\n";
  if (report) {
    const fs::path py = shipped(".venv/bin/python");
    const fs::path script = shipped("python/report.py");
    if (fs::exists(py) && fs::exists(script)) {
      const std::string cmd = "MPLBACKEND=Agg '" + py.string() + "' '" + script.string() + "' '" +
                              out + "'";
      if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "hmpc compare: the report script failed (%s)\n", cmd.c_str());
    } else {
      std::fprintf(stderr, "hmpc compare: no .venv or python/report.py: figures skipped\n");
    }
  }
  return 0;
}

int cmd_urdf(const std::string& robot) {
  const RobotDescription d = load_robot_description(shipped(robot));
  std::cout << d.urdf_xml;
  return 0;
}

int cmd_robots(std::vector<std::string> robots, const std::string& out) {
  if (robots.empty())
    for (const char* r : {"A", "B", "C", "D", "E", "ur5", "panda"})
      robots.push_back(std::string("robots/") + r + ".yaml");
  std::vector<RobotModel> models;
  for (const auto& r : robots) models.push_back(RobotModel::from_file(shipped(r)));
  if (!out.empty()) check_writable_dir(out);
  std::printf("%-12s %4s %28s %8s %14s %10s\n", "robot", "dof", "home ee position [m]",
              "reach[m]", "manipulability", "sigma_min");
  for (const auto& m : models) {
    KinematicsData kin(m);
    compute_kinematics(m, kin, m.home(), Vector::Zero(m.nv()));
    std::printf("%-12s %4d  [%7.3f %7.3f %7.3f] %8.3f %14.4g %10.4g\n", m.name().c_str(), m.nv(),
                kin.p.x(), kin.p.y(), kin.p.z(), m.reach(), manipulability(kin.J),
                smallest_singular_value(kin.J));
    if (!out.empty()) std::ofstream(fs::path(out) / (m.name() + ".urdf")) << m.description().urdf_xml;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hmpc: hierarchical MPC for modular robot arms of any morphology"};
  app.require_subcommand(1);

  std::string robot, task = "tasks/spiral.yaml", controller = "hmpc", settings, out;
  auto* run = app.add_subcommand("run", "run one closed loop and summarise it");
  run->add_option("--robot", robot, "robot YAML")->required();
  run->add_option("--task", task, "task YAML")->capture_default_str();
  run->add_option("--controller", controller, "hmpc | mpc | hqp")->capture_default_str();
  run->add_option("--settings", settings, "controller settings YAML (overrides defaults)");
  run->add_option("--out", out, "directory for summary.json and log.csv");
  SimulatorOptions sim;
  run->add_option("--noise-q", sim.position_noise, "std of measured joint position noise, rad");
  run->add_option("--noise-v", sim.velocity_noise, "std of measured joint velocity noise, rad/s");
  run->add_flag("--delay", sim.command_delay, "apply each command one period late");
  run->add_option("--seed", sim.seed, "noise seed");

  std::vector<std::string> robots, controllers;
  std::string compare_out = "results/compare";
  bool no_report = false;
  auto* compare = app.add_subcommand("compare", "every robot with every controller (paper IV-A)");
  compare->add_option("--robots", robots, "robot YAMLs (default robots/A..E.yaml)");
  compare->add_option("--task", task, "task YAML")->capture_default_str();
  compare->add_option("--controllers", controllers, "subset of hmpc mpc hqp");
  compare->add_option("--settings", settings, "controller settings YAML");
  compare->add_option("--out", compare_out, "output directory")->capture_default_str();
  compare->add_flag("--no-report", no_report, "skip the figures and report.md");

  std::string urdf_robot;
  auto* urdf = app.add_subcommand("urdf", "print the URDF of a robot file");
  urdf->add_option("robot", urdf_robot, "robot YAML")->required();

  std::vector<std::string> table_robots;
  std::string robots_out;
  auto* table = app.add_subcommand("robots", "table of robots (DoF, home pose, reach, conditioning)");
  table->add_option("robots", table_robots, "robot YAMLs (default: the shipped ones)");
  table->add_option("--out", robots_out, "write each robot's URDF here");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    if (*run) return cmd_run(robot, task, controller, settings, out, sim);
    if (*compare) return cmd_compare(robots, task, controllers, settings, compare_out, !no_report);
    if (*urdf) return cmd_urdf(urdf_robot);
    if (*table) return cmd_robots(table_robots, robots_out);
  } catch (const InputError& e) {
    std::fprintf(stderr, "hmpc: error: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hmpc: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmpc: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
