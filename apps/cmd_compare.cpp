// hmpc compare: every robot with every controller (paper section IV-A).
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "cli_common.hpp"

namespace hmpc::cli {

namespace {

/// Where compare finds the shipped tuned settings (relative to the working
/// directory, then the installed data).
constexpr const char* kDefaultTunedDir = "settings/tuned";

/// The same file given twice (by any path to it), as far as the filesystem
/// can tell without throwing.
fs::path identity(const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : c;
}

int compare(std::vector<std::string> robots, const std::string& task,
            std::vector<std::string> controllers, const std::string& settings_file,
            const std::string& preset, const std::string& tuned, const std::string& backend,
            const std::string& out, bool report, const PlantArgs& plant) {
  const std::string me = "hmpc compare";
  if (robots.empty())
    for (const char* r : {"A", "B", "C", "D", "E"})
      robots.push_back(std::string("robots/") + r + ".yaml");
  if (controllers.empty()) controllers = {"hmpc", "mpc", "hqp"};
  // Validate every input before the first run writes anything.
  std::vector<fs::path> seen_files;
  for (const auto& r : robots) {
    const fs::path id = identity(shipped_path(r));
    for (std::size_t i = 0; i < seen_files.size(); ++i)
      if (seen_files[i] == id)
        throw InputError(
            me, "--robots",
            "'" + r + "' is given twice (" + robots[i] + "); each robot runs once per controller");
    seen_files.push_back(id);
  }
  std::vector<RobotModel> models;
  for (const auto& r : robots) models.push_back(RobotModel::from_file(shipped_path(r)));
  // One directory per robot, named after it: two robots of one name would
  // write into each other's runs.
  std::vector<std::string> dirs;
  for (std::size_t i = 0; i < models.size(); ++i) {
    const std::string d = safe_file_name(models[i].name());
    for (std::size_t k = 0; k < i; ++k)
      if (dirs[k] == d)
        throw InputError(models[i].description().source.string(), "name",
                         "'" + models[i].name() + "' gives the run directory '" + d + "', as '" +
                             models[k].name() + "' of " + models[k].description().source.string() +
                             " does; give each robot its own name",
                         models[i].description().name_line);
    dirs.push_back(d);
  }
  const TaskSpec spec = load_task(shipped_path(task));
  std::vector<ControllerKind> kinds;
  for (const auto& c : controllers) {
    const ControllerKind k = controller_kind_from_string(c);
    for (const ControllerKind seen : kinds)
      if (seen == k)
        throw InputError(me, "--controllers",
                         "'" + c + "' is given twice; each controller runs once per robot");
    kinds.push_back(k);
  }
  RunOptions opt;
  const ControllerSettings base = settings_from(settings_file, preset);
  opt.backend = qp_backend_from_string(backend);
  apply_plant_options(me, plant, opt);
  // Each controller's settings: the base, then its tuned file's fields
  // (hmpc tune, docs/tuning.md) unless --tuned none; hmpc runs a preset or
  // a settings file it was given as it is.
  std::vector<ControllerSettings> settings;
  std::vector<std::string> tuned_files;
  for (const ControllerKind k : kinds) {
    ControllerSettings s = base;
    std::string used;
    const fs::path f = fs::path(tuned) / (std::string(to_string(k)) + ".yaml");
    std::error_code ec;
    // The oracle has no tuned settings: it reads dt and the limits only.
    const bool applies =
        tuned != "none" && k != ControllerKind::Oracle &&
        !(k == ControllerKind::Hmpc && (!preset.empty() || !settings_file.empty()));
    if (applies && fs::exists(shipped_path(f), ec)) {
      // The tuned fields are the default variant's: a baseline under the
      // paper preset runs them as its own, not as the paper's.
      if (k != ControllerKind::Hmpc) s.preset = Preset::Default;
      s = load_controller_settings(shipped_path(f), s);
      used = shipped_path(f).string();
    } else if (applies && fs::path(tuned).lexically_normal() != fs::path(kDefaultTunedDir)) {
      // Only the default directory may be absent (an installed copy
      // without it runs untuned, and says so below); a directory named
      // on the command line must hold every controller's file.
      throw InputError(me, "--tuned", "no " + f.string() + " for controller " + to_string(k));
    }
    settings.push_back(s);
    tuned_files.push_back(used);
  }
  for (const auto& m : models)
    for (std::size_t c = 0; c < kinds.size(); ++c) {
      opt.controller = kinds[c];
      opt.settings = settings[c];
      check_run(m, spec, opt);
    }
  const OutputDir dir(out);
  {
    std::vector<fs::path> targets = {dir.path() / "summary.json"};
    for (const auto& d : dirs)
      for (const ControllerKind k : kinds)
        for (const char* f : {"summary.json", "log.csv"})
          targets.push_back(dir.path() / d / to_string(k) / f);
    check_outputs(targets);
  }
  // The previous top-level summary would list runs this one is replacing:
  // it goes first, and the new one is written last, once every run is in.
  remove_file(dir.path() / "summary.json");
  opt.stop = &stop_flag();

  nlohmann::json all = {{"task", spec.name},
                        {"plant", to_string(opt.plant)},
                        {"servo", servo_name(opt.plant, opt.servo)},
                        {"robots", nlohmann::json::array()},
                        {"controllers", controllers},
                        {"tuned_settings", nlohmann::json::object()},
                        {"runs", nlohmann::json::array()}};
  for (const auto& m : models) all["robots"].push_back(m.name());
  for (std::size_t c = 0; c < kinds.size(); ++c) {
    all["tuned_settings"][to_string(kinds[c])] =
        tuned_files[c].empty() ? nlohmann::json(nullptr) : nlohmann::json(tuned_files[c]);
    std::printf("%s: %s\n", to_string(kinds[c]),
                tuned_files[c].empty() ? "untuned settings"
                                       : ("tuned settings from " + tuned_files[c]).c_str());
  }
  std::printf("%zu robots x %zu controllers on task '%s', %s plant\n", models.size(), kinds.size(),
              spec.name.c_str(), to_string(opt.plant));
  for (std::size_t i = 0; i < models.size(); ++i) {
    const RobotModel& m = models[i];
    if (dirs[i] != m.name())
      std::printf("%s: runs in %s/ (the name made safe as a directory name)\n", m.name().c_str(),
                  dirs[i].c_str());
    for (std::size_t c = 0; c < kinds.size(); ++c) {
      const ControllerKind kind = kinds[c];
      opt.controller = kind;
      opt.settings = settings[c];
      const RunResult r = run_closed_loop(m, spec, opt);
      throw_if_stopped(&stop_flag());
      const std::string sub = dirs[i] + "/" + to_string(kind);
      write_run(r, dir.subdir(sub), &stop_flag());
      print_summary_line(r.summary);
      all["runs"].push_back({{"robot", m.name()},
                             {"controller", to_string(kind)},
                             {"dir", sub},
                             {"summary", nlohmann::json::parse(summary_json(r.summary))}});
    }
  }
  write_file_atomic(dir.path() / "summary.json", all.dump(2) + "\n", &stop_flag());
  if (report) {
    const fs::path py = shipped_path(".venv/bin/python");
    const fs::path script = shipped_path("python/report.py");
    std::error_code ec;
    if (fs::exists(py, ec) && fs::exists(script, ec)) {
      // The 3-D replays first (DIR/view_ROBOT.html): report.html links them.
      if (write_views(dir.path(), models, "", "") != 0)
        std::fprintf(stderr, "hmpc compare: not every robot has a 3-D replay (above)\n");
      const int rc =
          run_program({py.string(), script.string(), dir.path().string()}, {"MPLBACKEND=Agg"});
      if (rc != 0)
        std::fprintf(stderr, "hmpc compare: the report script failed (exit status %d): %s %s %s\n",
                     rc, py.c_str(), script.c_str(), dir.path().c_str());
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
    std::string task = "tasks/spiral.yaml", settings, preset, out = "results/compare", backend,
                tuned = kDefaultTunedDir;
    bool no_report = false;
    PlantArgs plant;
  };
  auto a = std::make_shared<Args>();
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
  return {c, [a] {
            return compare(a->robots, a->task, a->controllers, a->settings, a->preset, a->tuned,
                           a->backend, a->out, !a->no_report, a->plant);
          }};
}

}  // namespace hmpc::cli
