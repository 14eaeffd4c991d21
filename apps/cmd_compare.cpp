// hmpc compare: every robot with every controller (paper section IV-A).
#include <cstdlib>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"

namespace hmpc::cli {

namespace {
int compare(std::vector<std::string> robots, const std::string& task,
            std::vector<std::string> controllers, const std::string& settings_file,
            const std::string& backend, const std::string& out, bool report) {
  if (robots.empty())
    for (const char* r : {"A", "B", "C", "D", "E"})
      robots.push_back(std::string("robots/") + r + ".yaml");
  if (controllers.empty()) controllers = {"hmpc", "mpc", "hqp"};
  // Validate every input before the first run writes anything.
  std::vector<RobotModel> models;
  for (const auto& r : robots) models.push_back(RobotModel::from_file(shipped(r)));
  const TaskSpec spec = load_task(shipped(task));
  std::vector<ControllerKind> kinds;
  for (const auto& c : controllers) kinds.push_back(controller_kind_from_string(c));
  RunOptions opt;
  opt.settings = settings_from(settings_file);
  opt.backend = qp_backend_from_string(backend);
  check_writable_dir(out);

  nlohmann::json all = {{"task", spec.name},
                        {"robots", nlohmann::json::array()},
                        {"controllers", controllers},
                        {"runs", nlohmann::json::array()}};
  for (const auto& m : models) all["robots"].push_back(m.name());
  std::printf("%zu robots x %zu controllers on task '%s'\n", models.size(), kinds.size(),
              spec.name.c_str());
  for (const auto& m : models)
    for (auto kind : kinds) {
      opt.controller = kind;
      const RunResult r = run_closed_loop(m, spec, opt);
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
      const std::string cmd =
          "MPLBACKEND=Agg '" + py.string() + "' '" + script.string() + "' '" + out + "'";
      if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "hmpc compare: the report script failed (%s)\n", cmd.c_str());
    } else {
      std::fprintf(stderr, "hmpc compare: no .venv or python/report.py: figures skipped\n");
    }
  }
  return 0;
}
}  // namespace

Command add_compare_command(CLI::App& app) {
  struct Args {
    std::vector<std::string> robots, controllers;
    std::string task = "tasks/spiral.yaml", settings, out = "results/compare", backend;
    bool no_report = false;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("compare", "every robot with every controller (paper IV-A)");
  c->add_option("--robots", a->robots, "robot YAMLs (default robots/A..E.yaml)");
  c->add_option("--task", a->task, "task YAML")->capture_default_str();
  c->add_option("--controllers", a->controllers, "subset of hmpc mpc hqp");
  c->add_option("--settings", a->settings, "controller settings YAML");
  c->add_option("--out", a->out, "output directory")->capture_default_str();
  add_qp_backend_option(c, a->backend);
  c->add_flag("--no-report", a->no_report, "skip the figures and report.md");
  return {c, [a] {
            return compare(a->robots, a->task, a->controllers, a->settings, a->backend, a->out,
                           !a->no_report);
          }};
}

}  // namespace hmpc::cli
