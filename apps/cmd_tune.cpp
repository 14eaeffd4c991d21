// hmpc tune: one tuning procedure for every controller (docs/tuning.md).
// The tuning is the library's (hmpc/eval/tune.hpp), the files io's
// (hmpc/io/results.hpp): this parses the flags, loads, prints and writes.
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <memory>
#include <thread>

#include "cli_common.hpp"
#include "hmpc/eval/tune.hpp"
#include "hmpc/io/results.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/random_arm.hpp"

namespace hmpc::cli {

namespace {

std::string format_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

struct TuneArgs {
  std::string controller, settings, preset, out;
  std::vector<std::string> robots, tasks, holdout_robots, holdout_tasks;
  int holdout_random = 0;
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
  list("--robots", a.robots);
  list("--tasks", a.tasks);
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

int tune_command(const TuneArgs& a, const std::string& command) {
  const std::string me = "hmpc tune";
  RunOptions opt;
  if (a.controller == "oracle")
    throw InputError(me, "--controller", "the oracle has no settings to tune (hmpc, mpc or hqp)");
  opt.controller = controller_kind_from_string(a.controller);
  opt.settings = settings_from(a.settings, a.preset);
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
  std::vector<std::unique_ptr<RobotModel>> models;
  auto load_robots = [&](const std::vector<std::string>& files) {
    std::vector<const RobotModel*> out;
    for (const auto& f : files) {
      models.push_back(std::make_unique<RobotModel>(load_robot(shipped_path(f))));
      out.push_back(models.back().get());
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
  const auto train_robots = load_robots(a.robots);
  const auto train_tasks = load_tasks(a.tasks);
  auto hold_robots = load_robots(a.holdout_robots);
  const auto hold_tasks = load_tasks(a.holdout_tasks);
  RandomArmOptions ro;
  for (int i = 0; i < a.holdout_random; ++i) {
    RandomArm arm = make_random_arm(a.tune.seed, static_cast<std::uint64_t>(i), ro,
                                    "random_" + std::to_string(i));
    models.push_back(std::make_unique<RobotModel>(std::move(arm.model)));
    hold_robots.push_back(models.back().get());
  }
  std::vector<TuneCase> train, hold;
  make_tune_cases(train_robots, train_tasks, hold_robots, hold_tasks, train, hold);
  for (const auto& c : train) check_run(*c.robot, c.task, opt);
  for (const auto& c : hold) check_run(*c.robot, c.task, opt);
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
  write_file_atomic(dir.path() / "tune.json", tune_json(r, a.tune, train, hold, h, command),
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
  c->add_option("--robots", a->robots, "training robot YAMLs")->capture_default_str();
  c->add_option("--tasks", a->tasks, "training task YAMLs")->capture_default_str();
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
  c->add_option("--holdout-robots", a->holdout_robots, "held-out robot YAMLs");
  c->add_option("--holdout-tasks", a->holdout_tasks, "held-out task YAMLs");
  c->add_option("--holdout-random", a->holdout_random, "held-out random arms (seeded by --seed)")
      ->capture_default_str();
  add_out_option(c, a->out, "output directory (settings.yaml, tune.json)")->required();
  return {c, [a] { return tune_command(*a, command_line(*a)); }};
}

}  // namespace hmpc::cli
