// hmpc compare: every robot with every controller (paper section IV-A). The
// runs are the library's (hmpc/eval/compare.hpp), the settings policy and
// the files io's: this parses the flags, prints, writes and calls the
// report script.
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "hmpc/eval/compare.hpp"
#include "hmpc/io/results.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"

namespace hmpc::cli {

namespace {

/// The same file given twice (by any path to it), as far as the filesystem
/// can tell without throwing.
fs::path identity(const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : c;
}

struct CompareArgs {
  std::vector<std::string> robots, controllers;
  std::string task = "tasks/spiral.yaml", settings, preset, out = "results/compare", backend,
              tuned = kDefaultTunedDir;
  bool no_report = false;
  double speed = 1.0;
  PlantArgs plant;
};

/// The comparison the flags describe, every input read and checked.
CompareOptions compare_options(const CompareArgs& a) {
  const std::string me = "hmpc compare";
  std::vector<std::string> robots = a.robots;
  if (robots.empty())
    for (const char* r : {"A", "B", "C", "D", "E"})
      robots.push_back(std::string("robots/") + r + ".yaml");
  std::vector<fs::path> seen;
  for (const auto& r : robots) {
    const fs::path id = identity(shipped_path(r));
    for (std::size_t i = 0; i < seen.size(); ++i)
      if (seen[i] == id)
        throw InputError(
            me, "--robots",
            "'" + r + "' is given twice (" + robots[i] + "); each robot runs once per controller");
    seen.push_back(id);
  }
  CompareOptions o;
  o.who = me;
  for (const auto& r : robots) o.robots.push_back(load_robot(shipped_path(r)));
  robot_dirs(o.robots);
  o.task = at_speed(me, load_task(shipped_path(a.task)), a.speed);
  if (!a.controllers.empty()) o.runners = a.controllers;
  check_runners(o.runners, me);
  const ControllerSettings base = settings_from(a.settings, a.preset);
  o.run.backend = qp_backend_from_string(a.backend);
  apply_plant_options(me, a.plant, o.run);
  o.run.settings = base;
  const bool hmpc_as_given = !a.preset.empty() || !a.settings.empty();
  for (const std::string& r : o.runners)
    o.settings.push_back(tuned_runner_settings(r, base, a.tuned, hmpc_as_given, me));
  check_compare(o);
  return o;
}

/// The figures, report.md and report.html of DIR (python/report.py), with
/// each robot's 3-D replay first (report.html links them).
void write_report(const fs::path& dir, const std::vector<RobotModel>& models) {
  const fs::path py = shipped_path(".venv/bin/python");
  const fs::path script = shipped_path("python/report.py");
  std::error_code ec;
  if (!fs::exists(py, ec) || !fs::exists(script, ec)) {
    std::fprintf(stderr, "hmpc compare: no .venv or python/report.py: figures skipped\n");
    return;
  }
  if (write_views(dir, models, "", "") != 0)
    std::fprintf(stderr, "hmpc compare: not every robot has a 3-D replay (above)\n");
  const int rc = run_program({py.string(), script.string(), dir.string()}, {"MPLBACKEND=Agg"});
  if (rc != 0)
    std::fprintf(stderr, "hmpc compare: the report script failed (exit status %d): %s %s %s\n", rc,
                 py.c_str(), script.c_str(), dir.c_str());
}

int compare(const CompareArgs& a) {
  CompareOptions o = compare_options(a);
  const std::vector<std::string> dirs = robot_dirs(o.robots);
  const OutputDir dir(a.out);
  {
    std::vector<fs::path> targets = {dir.path() / "summary.json"};
    for (const auto& d : dirs)
      for (const std::string& r : o.runners)
        for (const char* f : {"summary.json", "log.csv"}) targets.push_back(dir.path() / d / r / f);
    check_outputs(targets);
  }
  // The previous top-level summary would list runs this one is replacing:
  // it goes first, and the new one is written last, once every run is in.
  remove_file(dir.path() / "summary.json");
  o.run.stop = &stop_flag();
  for (std::size_t c = 0; c < o.runners.size(); ++c) {
    const std::string& f = o.settings[c].tuned_file;
    std::printf("%s: %s\n", o.runners[c].c_str(),
                f.empty() ? "untuned settings" : ("tuned settings from " + f).c_str());
  }
  std::printf("%zu robots x %zu controllers on task '%s', %s plant\n", o.robots.size(),
              o.runners.size(), o.task.name.c_str(), to_string(o.run.plant));
  for (std::size_t i = 0; i < o.robots.size(); ++i)
    if (dirs[i] != o.robots[i].name())
      std::printf("%s: runs in %s/ (the name made safe as a directory name)\n",
                  o.robots[i].name().c_str(), dirs[i].c_str());
  const CompareResult result = run_compare(o, [&](const CompareRun& run) {
    write_run(run.result, dir.subdir(dirs[run.robot] + "/" + run.runner), &stop_flag());
    print_summary_line(run.result.summary);
  });
  throw_if_stopped(&stop_flag());
  write_file_atomic(dir.path() / "summary.json", compare_summary_json(o, result, dirs),
                    &stop_flag());
  if (!a.no_report) write_report(dir.path(), o.robots);
  return 0;
}

}  // namespace

Command add_compare_command(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  auto* c = app.add_subcommand("compare", "every robot with every controller (paper IV-A)");
  c->add_option("--robots", a->robots, "robot YAMLs (default robots/A..E.yaml)");
  c->add_option("--task", a->task, "task YAML")->capture_default_str();
  c->add_option("--controllers", a->controllers,
                "subset of hmpc mpc hqp oracle (default: the three controllers; oracle adds the "
                "offline bound, docs/oracle.md, and the report's gap to it)");
  c->add_option("--settings", a->settings, "controller settings YAML");
  add_preset_option(c, a->preset);
  c->add_option("--tuned", a->tuned,
                "directory of each controller's tuned settings (CONTROLLER.yaml, from hmpc tune), "
                "applied over the base settings; none: untuned")
      ->capture_default_str();
  add_out_option(c, a->out, "output directory")->capture_default_str();
  add_qp_backend_option(c, a->backend);
  c->add_flag("--no-report", a->no_report, "skip the figures and report.md");
  add_plant_options(c, a->plant);
  add_speed_option(c, a->speed);
  return {c, [a] { return compare(*a); }};
}

}  // namespace hmpc::cli
