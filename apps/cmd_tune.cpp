// hmpc tune: one tuning procedure for every controller (docs/tuning.md).
#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_common.hpp"
#include "hmpc/eval/tune.hpp"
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

/// Geometric mean of the high medians (m), feasible count, worst secondary ratio to the bound.
struct SetSummary {
  double geomean_high = 0, geomean_low = 0;
  int completed = 0, clean = 0, within_bound = 0, cases = 0;
  double objective = 0;
};

SetSummary summarise(const std::vector<CaseScore>& s, const std::vector<double>& bounds,
                     const TuneObjective& o) {
  SetSummary r;
  r.cases = static_cast<int>(s.size());
  double logsum = 0, logsum_low = 0;
  for (std::size_t c = 0; c < s.size(); ++c) {
    logsum += std::log10(std::max(s[c].high_median, o.floor));
    logsum_low += std::log10(std::max(s[c].low_median, o.floor));
    r.completed += s[c].completed;
    r.clean += s[c].violations == 0;
    r.within_bound += !over_secondary_bound(s[c], bounds[c]);
  }
  r.geomean_high = s.empty() ? 0 : std::pow(10.0, logsum / static_cast<double>(s.size()));
  r.geomean_low = s.empty() ? 0 : std::pow(10.0, logsum_low / static_cast<double>(s.size()));
  r.objective = tune_objective(s, bounds, o);
  return r;
}

nlohmann::json scores_json(const std::vector<TuneCase>& cases, const std::vector<CaseScore>& s,
                           const std::vector<double>& bounds) {
  nlohmann::json a = nlohmann::json::array();
  for (std::size_t c = 0; c < cases.size(); ++c)
    a.push_back({{"case", cases[c].label},
                 {"completed", s[c].completed},
                 {"violations", s[c].violations},
                 {"high_median_m", s[c].high_median},
                 {"high_max_m", s[c].high_max},
                 {"low_median_rad", s[c].low_median},
                 {"low_bound_rad", bounds[c]}});
  return a;
}

nlohmann::json summary_json(const SetSummary& s) {
  return {{"objective", s.objective},
          {"geomean_high_median_m", s.geomean_high},
          {"geomean_low_median_rad", s.geomean_low},
          {"cases", s.cases},
          {"completed", s.completed},
          {"zero_violations", s.clean},
          {"within_secondary_bound", s.within_bound}};
}

void print_set(const char* what, const SetSummary& s) {
  std::printf(
      "  %-6s objective %8.4f  geomean |ep| median %9.3f um  |eo| median %7.4f rad  "
      "completed %d/%d  no violation %d/%d  secondary within bound %d/%d\n",
      what, s.objective, s.geomean_high * 1e6, s.geomean_low, s.completed, s.cases, s.clean,
      s.cases, s.within_bound, s.cases);
}

/// The tuned fields as a settings file: applied on top of the base settings.
std::string settings_yaml(const TuneResult& r, const TuneArgs& a, const std::string& command) {
  std::string y = "# hmpc tune: the tuned settings of '" + a.controller + "' (docs/tuning.md).\n";
  y += "# Made by: " + command + "\n";
  char line[160];
  const TuneCandidate& best = r.history[r.best];
  std::snprintf(line, sizeof line,
                "# Objective %.6g (start %.6g) over %zu cases, %zu candidates.\n", best.objective,
                r.history[0].objective, best.scores.size(), r.history.size());
  y += line;
  y += "# Only the searched fields: every other setting stays as the base gives it.\n";
  for (std::size_t j = 0; j < r.parameters.size(); ++j) {
    std::snprintf(line, sizeof line, "%s: %.*g\n", r.parameters[j].name.c_str(),
                  a.tune.significant_digits, best.values[j]);
    y += line;
  }
  return y;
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
  opt.controller = controller_kind_from_string(a.controller);
  if (opt.controller == ControllerKind::Oracle)
    throw InputError(me, "--controller", "the oracle has no settings to tune (hmpc, mpc or hqp)");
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
      models.push_back(std::make_unique<RobotModel>(RobotModel::from_file(shipped_path(f))));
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
  // A pair is named robot/task; a held-out pair named like a training one
  // (the same robot or task given in both lists) is left out.
  auto make_cases = [](const std::vector<const RobotModel*>& rs, const std::vector<TaskSpec>& ts,
                       std::vector<TuneCase>& out, const std::vector<TuneCase>* exclude) {
    for (const auto* r : rs)
      for (const auto& t : ts) {
        TuneCase c{r, t, r->name() + "/" + t.name};
        const auto same = [&c](const TuneCase& o) { return o.label == c.label; };
        if (std::any_of(out.begin(), out.end(), same)) continue;
        if (exclude && std::any_of(exclude->begin(), exclude->end(), same)) continue;
        out.push_back(std::move(c));
      }
  };
  std::vector<TuneCase> train, hold;
  make_cases(train_robots, train_tasks, train, nullptr);
  // Held out: every (robot, task) pair of the union that is not a training pair.
  make_cases(hold_robots, train_tasks, hold, &train);
  make_cases(hold_robots, hold_tasks, hold, &train);
  make_cases(train_robots, hold_tasks, hold, &train);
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
  const TuneCandidate& start = r.history[0];
  const TuneCandidate& best = r.history[r.best];
  std::printf("training (%zu cases):\n", train.size());
  const SetSummary s0 = summarise(start.scores, r.bounds, a.tune.objective);
  const SetSummary s1 = summarise(best.scores, r.bounds, a.tune.objective);
  print_set("start", s0);
  print_set("tuned", s1);

  nlohmann::json j;
  j["controller"] = a.controller;
  j["command"] = command;
  j["seed"] = a.tune.seed;
  j["budget"] = a.tune.budget;
  j["objective"] = {{"secondary_slack", a.tune.objective.secondary_slack},
                    {"failure_penalty", a.tune.objective.failure_penalty},
                    {"secondary_penalty", a.tune.objective.secondary_penalty},
                    {"floor_m", a.tune.objective.floor}};
  j["parameters"] = nlohmann::json::array();
  for (const auto& p : r.parameters)
    j["parameters"].push_back({{"name", p.name}, {"lo", p.lo}, {"hi", p.hi}, {"log", p.log_scale}});
  j["best"] = r.best;
  j["tuned"] = nlohmann::json::object();
  for (std::size_t k = 0; k < r.parameters.size(); ++k)
    j["tuned"][r.parameters[k].name] = best.values[k];
  j["training"] = {{"start", summary_json(s0)},
                   {"tuned", summary_json(s1)},
                   {"start_cases", scores_json(train, start.scores, r.bounds)},
                   {"tuned_cases", scores_json(train, best.scores, r.bounds)}};
  j["history"] = nlohmann::json::array();
  for (const auto& c : r.history) {
    nlohmann::json h = {{"generation", c.generation}, {"objective", c.objective}};
    for (std::size_t k = 0; k < r.parameters.size(); ++k) h[r.parameters[k].name] = c.values[k];
    j["history"].push_back(h);
  }
  if (!hold.empty()) {
    // The held-out bounds come from the start point on the held-out cases.
    const auto hs =
        score_cases(hold, {start.settings, best.settings}, opt, a.tune.threads, opt.stop);
    throw_if_stopped(&stop_flag());
    std::vector<double> hb;
    for (const auto& s : hs[0])
      hb.push_back((1.0 + a.tune.objective.secondary_slack) * s.low_median);
    const SetSummary h0 = summarise(hs[0], hb, a.tune.objective);
    const SetSummary h1 = summarise(hs[1], hb, a.tune.objective);
    std::printf("held out (%zu cases):\n", hold.size());
    print_set("start", h0);
    print_set("tuned", h1);
    j["holdout"] = {{"start", summary_json(h0)},
                    {"tuned", summary_json(h1)},
                    {"start_cases", scores_json(hold, hs[0], hb)},
                    {"tuned_cases", scores_json(hold, hs[1], hb)}};
  }
  write_file_atomic(dir.path() / "tune.json", j.dump(2) + "\n", &stop_flag());
  write_file_atomic(dir.path() / "settings.yaml", settings_yaml(r, a, command), &stop_flag());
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
