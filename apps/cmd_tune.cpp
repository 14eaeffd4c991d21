// hmpc tune: one tuning procedure for every controller (docs/tuning.md).
// The tuning is the library's (hmpc/eval/tune.hpp), the files io's
// (hmpc/io/results.hpp): this parses the flags, loads, prints and writes.
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>

#include "cli_common.hpp"
#include "hmpc/eval/tune.hpp"
#include "hmpc/io/case_file.hpp"
#include "hmpc/io/results.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/random_arm.hpp"

namespace hmpc::cli {

namespace {

/// `v` as %g prints it, or with 17 digits when %g would not read back as
/// `v`: a recorded command reruns exactly, and short values stay short.
std::string format_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  if (std::strtod(b, nullptr) != v) std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

struct TuneArgs {
  std::string controller, settings, preset, out, cases;
  std::vector<std::string> robots, tasks, holdout_robots, holdout_tasks;
  int holdout_random = 0;
  /// The disturbances' seeds: every case runs once per seed.
  std::vector<unsigned> run_seeds{1};
  PlantArgs plant;
  TuneSettings tune;
};

void print_set(const char* what, const TuneSetSummary& s) {
  std::printf(
      "  %-6s objective %8.4f  geomean |ep| median %9.3f um  |eo| median %7.4f rad  "
      "completed %d/%d  no violation %d/%d  secondary within bound %d/%d\n",
      what, s.objective, s.geomean_high * 1e6, s.geomean_low, s.completed, s.cases, s.clean,
      s.cases, s.within_bound, s.cases);
}

/// The command that reproduces this run, for the files' headers.
std::string command_line(const TuneArgs& a) {
  std::string s = "hmpc tune --controller " + a.controller;
  auto list = [&s](const char* flag, const std::vector<std::string>& v) {
    if (v.empty()) return;
    s += std::string(" ") + flag;
    for (const auto& x : v) s += " " + x;
  };
  if (!a.cases.empty()) {
    s += " --cases " + a.cases;
  } else {
    list("--robots", a.robots);
    list("--tasks", a.tasks);
  }
  if (a.plant.plant != "kinematic") s += " --plant " + a.plant.plant;
  if (a.plant.servo != "ideal") s += " --servo " + a.plant.servo;
  const PlantOptions& d = a.plant.disturbances;
  if (d.command_delay) s += " --delay";
  if (d.position_noise > 0) s += " --noise-q " + format_number(d.position_noise);
  if (d.velocity_noise > 0) s += " --noise-v " + format_number(d.velocity_noise);
  if (d.model_error > 0) s += " --model-error " + format_number(d.model_error);
  if (d.payload > 0) s += " --payload " + format_number(d.payload);
  if (a.plant.uninformed) s += " --uninformed";
  if (a.run_seeds != std::vector<unsigned>{1}) {
    s += " --run-seeds";
    for (unsigned r : a.run_seeds) s += " " + std::to_string(r);
  }
  s += " --budget " + std::to_string(a.tune.budget) + " --seed " + std::to_string(a.tune.seed);
  if (!a.settings.empty()) s += " --settings " + a.settings;
  if (!a.preset.empty()) s += " --preset " + a.preset;
  list("--holdout-robots", a.holdout_robots);
  list("--holdout-tasks", a.holdout_tasks);
  if (a.holdout_random > 0) s += " --holdout-random " + std::to_string(a.holdout_random);
  if (a.tune.objective.secondary_slack != TuneObjective{}.secondary_slack)
    s += " --secondary-slack " + format_number(a.tune.objective.secondary_slack);
  return s;
}

/// The robots a tuning runs (kept alive here) and its cases, one per listed
/// case (or robot x task pair) and run seed.
struct TuneInputs {
  std::vector<std::unique_ptr<RobotModel>> models;
  std::vector<TuneCase> train, hold;
};

/// Every robot and task of `a` loaded and checked (InputError naming the
/// file or flag), the cases made from the case file or the lists.
TuneInputs load_tune_inputs(const TuneArgs& a) {
  TuneInputs in;
  auto load_robots = [&](const std::vector<std::string>& files) {
    std::vector<const RobotModel*> out;
    for (const auto& f : files) {
      in.models.push_back(std::make_unique<RobotModel>(load_robot(shipped_path(f))));
      out.push_back(in.models.back().get());
    }
    return out;
  };
  auto load_tasks = [&](const std::vector<std::string>& files) {
    std::vector<TaskSpec> out;
    for (const auto& f : files) {
      TaskSpec t = load_task(shipped_path(f));
      try {
        check_tune_task(t);
      } catch (const std::invalid_argument& e) {
        const std::string m = e.what(), prefix = "priorities: ";
        throw InputError(f, "priorities", m.rfind(prefix, 0) == 0 ? m.substr(prefix.size()) : m);
      }
      out.push_back(std::move(t));
    }
    return out;
  };
  if (!a.cases.empty()) {
    // Each case's robot loaded once per file, its task at the case's speed.
    const CaseList list = load_case_list(a.cases);
    std::vector<std::string> loaded;
    auto robot = [&](const fs::path& f) -> const RobotModel* {
      for (std::size_t i = 0; i < loaded.size(); ++i)
        if (loaded[i] == f.string()) return in.models[i].get();
      in.models.push_back(std::make_unique<RobotModel>(load_robot(f)));
      loaded.push_back(f.string());
      return in.models.back().get();
    };
    // A refusal of a case's files or speed names the case file, the case
    // and its line, with the file's own message.
    auto in_case = [&a](const CaseEntry& e, const char* key, const auto& load) {
      try {
        return load();
      } catch (const InputError& err) {
        throw InputError(a.cases, e.field + "." + key, err.what(), e.line);
      }
    };
    auto to_cases = [&](const std::vector<CaseEntry>& entries, std::vector<TuneCase>& out) {
      for (const CaseEntry& e : entries) {
        const RobotModel* r = in_case(e, "robot", [&] { return robot(e.robot); });
        TaskSpec t = in_case(e, "task", [&] {
          TaskSpec task = load_task(e.task);
          try {
            check_tune_task(task);
          } catch (const std::invalid_argument& x) {
            const std::string m = x.what(), prefix = "priorities: ";
            throw InputError(e.task.string(), "priorities",
                             m.rfind(prefix, 0) == 0 ? m.substr(prefix.size()) : m);
          }
          return task;
        });
        t = in_case(e, "speed", [&] { return e.speed == 1.0 ? t : time_scaled(t, e.speed); });
        std::string label = r->name() + "/" + t.name + "@" + format_number(e.speed);
        out.push_back({r, std::move(t), std::move(label), std::nullopt});
      }
    };
    to_cases(list.training, in.train);
    to_cases(list.heldout, in.hold);
  } else {
    const auto train_robots = load_robots(a.robots);
    const auto train_tasks = load_tasks(a.tasks);
    auto hold_robots = load_robots(a.holdout_robots);
    const auto hold_tasks = load_tasks(a.holdout_tasks);
    RandomArmOptions ro;
    for (int i = 0; i < a.holdout_random; ++i) {
      RandomArm arm = make_random_arm(a.tune.seed, static_cast<std::uint64_t>(i), ro,
                                      "random_" + std::to_string(i));
      in.models.push_back(std::make_unique<RobotModel>(std::move(arm.model)));
      hold_robots.push_back(in.models.back().get());
    }
    make_tune_cases(train_robots, train_tasks, hold_robots, hold_tasks, in.train, in.hold);
  }
  // One case per listed case and disturbance seed (the seed in its label
  // when there are several).
  auto per_seed = [&a](std::vector<TuneCase>& cs) {
    std::vector<TuneCase> out;
    for (const TuneCase& c : cs)
      for (unsigned r : a.run_seeds) {
        TuneCase x = c;
        x.seed = r;
        if (a.run_seeds.size() > 1) x.label += "#" + std::to_string(r);
        out.push_back(std::move(x));
      }
    cs = std::move(out);
  };
  per_seed(in.train);
  per_seed(in.hold);
  return in;
}

int tune_command(const TuneArgs& a, const std::string& command) {
  const std::string me = "hmpc tune";
  RunOptions opt;
  if (a.controller == "oracle")
    throw InputError(me, "--controller", "the oracle has no settings to tune (hmpc, mpc or hqp)");
  opt.controller = controller_kind_from_string(a.controller);
  opt.settings = settings_from(a.settings, a.preset);
  apply_plant_options(me, a.plant, opt);
  if (a.run_seeds.empty() || a.run_seeds.size() > 100)
    throw InputError(me, "--run-seeds", "expected 1 to 100 seeds");
  for (std::size_t i = 0; i < a.run_seeds.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (a.run_seeds[i] == a.run_seeds[j])
        throw InputError(me, "--run-seeds",
                         "seed " + std::to_string(a.run_seeds[i]) +
                             " is given twice (each case would count twice)");
  auto in_range = [&me](const char* flag, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      throw InputError(me, flag,
                       "must be in [" + format_number(lo) + ", " + format_number(hi) + "], got " +
                           format_number(v));
  };
  in_range("--budget", a.tune.budget, 0, 100000);
  in_range("--threads", a.tune.threads, 1, 256);
  in_range("--secondary-slack", a.tune.objective.secondary_slack, 0, 10);
  in_range("--holdout-random", a.holdout_random, 0, 1000);
  a.tune.validate();
  if (a.tune.budget > 0 && opt.settings.preset == Preset::Paper)
    throw InputError(me, a.preset.empty() ? "--settings" : "--preset",
                     "the paper preset forces error_saturation and regularisation_jerk_time to 0, "
                     "which tune searches: tune the default variant, or score the preset alone "
                     "with --budget 0");
  // Every input loaded and checked before anything is written.
  TuneInputs in = load_tune_inputs(a);
  std::vector<TuneCase>& train = in.train;
  std::vector<TuneCase>& hold = in.hold;
  for (const auto& c : train) check_run(*c.robot, c.task, opt);
  for (const auto& c : hold) check_run(*c.robot, c.task, opt);
  if (train.empty()) throw InputError(me, "--robots", "no training case (robot x task)");
  const OutputDir dir(a.out);
  check_outputs({dir.path() / "tune.json", dir.path() / "settings.yaml"});
  opt.stop = &stop_flag();

  std::printf("hmpc tune: %s on %zu training cases, budget %d, seed %" PRIu64 ", %d threads\n",
              a.controller.c_str(), train.size(), a.tune.budget, a.tune.seed, a.tune.threads);
  int printed = 0;
  const TuneResult r = tune(train, opt, a.tune, [&](const TuneResult& p) {
    for (; printed < static_cast<int>(p.history.size()); ++printed) {
      const TuneCandidate& c = p.history[printed];
      std::printf("  %3d gen %2d  f %9.4f ", printed, c.generation, c.objective);
      for (std::size_t j = 0; j < c.values.size(); ++j)
        std::printf(" %s=%.4g", p.parameters[j].name.c_str(), c.values[j]);
      std::printf("\n");
    }
    std::fflush(stdout);
  });
  throw_if_stopped(&stop_flag());
  const TuneObjective& o = a.tune.objective;
  std::printf("training (%zu cases):\n", train.size());
  print_set("start", summarise_scores(r.history[0].scores, r.bounds, o));
  print_set("tuned", summarise_scores(r.history[r.best].scores, r.bounds, o));
  const HoldoutScores h = score_holdout(hold, r, opt, a.tune);
  throw_if_stopped(&stop_flag());
  if (!hold.empty()) {
    std::printf("held out (%zu cases):\n", hold.size());
    print_set("start", summarise_scores(h.start, h.bounds, o));
    print_set("tuned", summarise_scores(h.tuned, h.bounds, o));
  }
  write_file_atomic(dir.path() / "tune.json", tune_json(r, a.tune, train, hold, h, opt, command),
                    &stop_flag());
  write_file_atomic(dir.path() / "settings.yaml", tuned_settings_yaml(r, a.tune, command),
                    &stop_flag());
  std::printf("wrote %s/settings.yaml and tune.json\n", dir.path().c_str());
  return 0;
}

}  // namespace

Command add_tune_command(CLI::App& app) {
  auto a = std::make_shared<TuneArgs>();
  a->robots = {"robots/A.yaml", "robots/B.yaml", "robots/C.yaml", "robots/D.yaml", "robots/E.yaml"};
  a->tasks = {"tasks/spiral.yaml", "tasks/square.yaml"};
  a->tune.threads = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 256u));
  auto* c = app.add_subcommand("tune", "tune a controller's free settings (docs/tuning.md)");
  c->add_option("--controller", a->controller, "hmpc | mpc | hqp")->required();
  auto* robots =
      c->add_option("--robots", a->robots, "training robot YAMLs")->capture_default_str();
  auto* tasks = c->add_option("--tasks", a->tasks, "training task YAMLs")->capture_default_str();
  auto* cases = c->add_option("--cases", a->cases,
                              "case file: training and held-out (robot, task, speed) cases "
                              "instead of the robot and task lists (docs/tuning.md)");
  add_plant_options(c, a->plant, /*with_seed=*/false);
  c->add_option("--run-seeds", a->run_seeds,
                "seeds of the noise and the model error: every case runs once per seed")
      ->capture_default_str();
  c->add_option("--budget", a->tune.budget, "candidates after the start point")
      ->capture_default_str();
  c->add_option("--seed", a->tune.seed, "CMA-ES seed (and the held-out random arms')")
      ->capture_default_str();
  c->add_option("--threads", a->tune.threads, "worker threads (the result does not depend on it)")
      ->capture_default_str();
  c->add_option("--secondary-slack", a->tune.objective.secondary_slack,
                "allowed secondary-error growth over the start point, fraction")
      ->capture_default_str();
  c->add_option("--settings", a->settings, "start point: a settings YAML");
  add_preset_option(c, a->preset);
  auto* hr = c->add_option("--holdout-robots", a->holdout_robots, "held-out robot YAMLs");
  auto* ht = c->add_option("--holdout-tasks", a->holdout_tasks, "held-out task YAMLs");
  auto* hn = c->add_option("--holdout-random", a->holdout_random,
                           "held-out random arms (seeded by --seed)")
                 ->capture_default_str();
  for (CLI::Option* o : {robots, tasks, hr, ht, hn}) cases->excludes(o);
  add_out_option(c, a->out, "output directory (settings.yaml, tune.json)")->required();
  return {c, [a] { return tune_command(*a, command_line(*a)); }};
}

}  // namespace hmpc::cli
