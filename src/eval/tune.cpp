#include "hmpc/eval/tune.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <exception>
#include <numeric>
#include <random>
#include <stdexcept>
#include <thread>

#include "eval/cma_es.hpp"

namespace hmpc {
namespace {

/// The settings field of a tuned parameter's name (its settings-file key).
const SettingField& field(const std::string& name) {
  for (const ControllerKind k : {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp})
    for (const TuneParameter& p : tune_parameters(k))
      if (p.name == name)
        if (const SettingField* f = find_setting_field(name)) return *f;
  throw std::invalid_argument("tune: '" + name + "' is not a tuned setting");
}

/// Ranking penalty per squared unit-cube distance of a CMA-ES point outside
/// the cube (it is evaluated at its projection): large enough that the mean
/// drifts back inside, small next to the objective's failure penalties.
constexpr double kOutsidePenalty = 10.0;

/// `x` rounded to `digits` significant decimal digits (|x| >= 1e-280: the
/// settings' ranges; smaller values are returned as they are).
double round_significant(double x, int digits) {
  if (x == 0.0 || !std::isfinite(x) || std::fabs(x) < 1e-280) return x;
  const double e = std::floor(std::log10(std::fabs(x))) - (digits - 1);
  // Divide or multiply by an exact power of ten: the result is then the
  // double nearest the decimal, the one a settings file's "%.{digits}g" reads back.
  if (e >= 0) {
    const double p = std::pow(10.0, e);
    return std::round(x / p) * p;
  }
  const double p = std::pow(10.0, -e);
  return std::round(x * p) / p;
}

double to_unit(const TuneParameter& p, double v) {
  const double u = p.log_scale ? (std::log(v) - std::log(p.lo)) / (std::log(p.hi) - std::log(p.lo))
                               : (v - p.lo) / (p.hi - p.lo);
  return std::clamp(u, 0.0, 1.0);
}

double from_unit(const TuneParameter& p, double u) {
  u = std::clamp(u, 0.0, 1.0);
  const double v = p.log_scale ? std::exp(std::log(p.lo) + u * (std::log(p.hi) - std::log(p.lo)))
                               : p.lo + u * (p.hi - p.lo);
  return std::clamp(v, p.lo, p.hi);
}

CaseScore score_of(const RunSummary& s) {
  CaseScore c;
  c.completed = s.completed;
  c.violations = s.violations.total();
  c.high_median = s.position_error[3].median;
  c.high_max = s.position_error[3].max;
  c.low_median = s.orientation_error[3].median;
  return c;
}

}  // namespace

const std::vector<TuneParameter>& tune_parameters(ControllerKind kind) {
  static const TuneParameter accel{"regularisation_accel_fraction", 0.3, 1e6, true,
                                   "joint-acceleration damping against tracking"};
  static const TuneParameter vel{"regularisation_velocity_fraction", 0.03, 1e3, true,
                                 "joint-velocity damping (singularities) against tracking"};
  static const TuneParameter sat{"error_saturation", 0.01, 100.0, true,
                                 "how hard a far reference pulls, in tolerances"};
  static const TuneParameter jerk{"regularisation_jerk_time", 1e-5, 0.03, true,
                                  "smoothness of the planned accelerations (N > 1)"};
  static const TuneParameter ratio{"mpc_secondary_ratio", 1e-5, 1.0, true,
                                   "mpc's secondary weight against its primary"};
  static const TuneParameter pull{"planner_weight", 1.0, 1e6, true,
                                  "how far the levels follow the plan against their own tasks"};
  static const std::vector<TuneParameter> hmpc{accel, vel, sat, jerk, pull};
  static const std::vector<TuneParameter> mpc{accel, vel, sat, jerk, ratio, pull};
  static const std::vector<TuneParameter> hqp{accel, vel, sat, pull};
  switch (kind) {
    case ControllerKind::Hmpc:
      return hmpc;
    case ControllerKind::Mpc:
      return mpc;
    case ControllerKind::Hqp:
      return hqp;
  }
  return hmpc;
}

void set_tuned_field(ControllerSettings& base, const std::string& name, double value) {
  field(name).set_number(base, value);
}

double get_tuned_field(const ControllerSettings& s, const std::string& name) {
  return field(name).number(s);
}

void TuneObjective::validate() const {
  auto check = [](double v, const char* name, bool positive) {
    if (!std::isfinite(v) || v < 0.0 || (positive && v == 0.0))
      throw std::invalid_argument(std::string("TuneObjective::") + name + ": must be finite and " +
                                  (positive ? "> 0" : ">= 0"));
  };
  check(secondary_slack, "secondary_slack", false);
  check(failure_penalty, "failure_penalty", false);
  check(bound_penalty, "bound_penalty", false);
  check(secondary_penalty, "secondary_penalty", false);
  check(floor, "floor", true);
  if (!(bound_penalty < failure_penalty))
    throw std::invalid_argument(
        "TuneObjective::bound_penalty: must be < failure_penalty (a case lost costs more than a "
        "case over its secondary bound)");
}

void TuneSettings::validate() const {
  if (budget < 0 || budget > 100000)
    throw std::invalid_argument("TuneSettings::budget: must be in [0, 100000]");
  if (!(initial_step > 0.0 && initial_step <= 1.0))
    throw std::invalid_argument("TuneSettings::initial_step: must be in (0, 1]");
  if (threads < 1 || threads > 256)
    throw std::invalid_argument("TuneSettings::threads: must be in [1, 256]");
  if (significant_digits < 1 || significant_digits > 17)
    throw std::invalid_argument("TuneSettings::significant_digits: must be in [1, 17]");
  objective.validate();
}

namespace {
/// A non-finite error counts as a large one (1 km, rad).
double finite_or_large(double e) { return std::isfinite(e) ? e : 1e3; }
}  // namespace

double secondary_bound(const CaseScore& start, const TuneObjective& o) {
  return (1.0 + o.secondary_slack) * std::max(finite_or_large(start.low_median), o.floor);
}

bool over_secondary_bound(const CaseScore& s, double bound) {
  return finite_or_large(s.low_median) > bound;
}

double tune_objective(const std::vector<CaseScore>& scores, const std::vector<double>& bounds,
                      const TuneObjective& o) {
  if (scores.size() != bounds.size())
    throw std::invalid_argument("tune_objective: " + std::to_string(scores.size()) +
                                " scores but " + std::to_string(bounds.size()) + " bounds");
  if (scores.empty()) throw std::invalid_argument("tune_objective: no case scored");
  double logs = 0.0, penalties = 0.0;
  for (std::size_t c = 0; c < scores.size(); ++c) {
    const CaseScore& s = scores[c];
    logs += std::log10(std::max(finite_or_large(s.high_median), o.floor));
    if (!s.completed || s.violations > 0) penalties += o.failure_penalty;
    if (over_secondary_bound(s, bounds[c]))
      penalties +=
          o.bound_penalty +
          std::min(o.secondary_penalty * std::log10(finite_or_large(s.low_median) / bounds[c]),
                   0.9 * (o.failure_penalty - o.bound_penalty));
  }
  return logs / static_cast<double>(scores.size()) + penalties;
}

void check_tune_task(const TaskSpec& task) {
  for (const auto& ph : task.phases) {
    const auto& pr = ph.priorities;
    if (!(pr.high[0] && pr.high[1] && pr.high[2]) || pr.high[3] || pr.high[4] || pr.high[5])
      throw std::invalid_argument(
          "priorities: hmpc tune scores the position as the high priority: every phase needs "
          "high: [x, y, z] and no rotation among them (phase '" +
          ph.name + "' of task '" + task.name + "')");
  }
}

std::vector<std::vector<CaseScore>> score_cases(const std::vector<TuneCase>& cases,
                                                const std::vector<ControllerSettings>& settings,
                                                const RunOptions& options, int threads,
                                                const std::atomic<int>* stop) {
  if (threads < 1) throw std::invalid_argument("score_cases: threads must be >= 1");
  for (const auto& c : cases)
    if (!c.robot) throw std::invalid_argument("score_cases: case '" + c.label + "' has no robot");
  const std::size_t jobs = cases.size() * settings.size();
  std::vector<std::vector<CaseScore>> out(settings.size(), std::vector<CaseScore>(cases.size()));
  // One slot per job: no two threads write the same memory, and the error
  // rethrown is the first by job index, whatever thread met it first.
  std::vector<std::exception_ptr> errors(jobs);
  std::atomic<std::size_t> next{0};
  auto worker = [&]() noexcept {
    for (std::size_t j; (j = next.fetch_add(1)) < jobs;) {
      if (stop && stop->load()) return;
      const std::size_t cand = j / cases.size(), c = j % cases.size();
      try {
        RunOptions opt = options;
        opt.settings = settings[cand];
        if (cases[c].seed) opt.disturbances.seed = *cases[c].seed;
        opt.stop = stop;
        opt.observer = nullptr;
        out[cand][c] = score_of(run_closed_loop(*cases[c].robot, cases[c].task, opt).summary);
      } catch (...) {
        errors[j] = std::current_exception();
      }
    }
  };
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(jobs)));
  std::vector<std::thread> pool;
  for (int i = 1; i < n; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return out;
}

TuneResult tune(const std::vector<TuneCase>& cases, const RunOptions& options,
                const TuneSettings& ts, const TuneProgress& progress) {
  ts.validate();
  options.validate();
  if (cases.empty()) throw std::invalid_argument("tune: no case to tune on");
  if (ts.budget > 0 && options.settings.preset == Preset::Paper)
    throw std::invalid_argument(
        "preset: the paper preset forces error_saturation and regularisation_jerk_time to 0, "
        "which tune searches; tune the default variant (budget 0 only scores the preset)");
  for (const auto& c : cases) {
    if (!c.robot) throw std::invalid_argument("tune: case '" + c.label + "' has no robot");
    check_tune_task(c.task);
    check_run(*c.robot, c.task, options);
  }
  TuneResult r;
  r.controller = options.controller;
  r.parameters = tune_parameters(options.controller);
  const int d = static_cast<int>(r.parameters.size());
  auto candidate = [&](const Eigen::VectorXd& u, int generation) {
    TuneCandidate c;
    c.settings = options.settings;
    c.generation = generation;
    for (int j = 0; j < d; ++j) {
      const double v = round_significant(from_unit(r.parameters[j], u[j]), ts.significant_digits);
      set_tuned_field(c.settings, r.parameters[j].name, v);
      c.values.push_back(v);
    }
    c.settings.validate();
    return c;
  };
  // The start point: the given settings, rounded as every candidate is (their
  // values may lie outside the ranges; the search starts from their projection).
  TuneCandidate start;
  start.settings = options.settings;
  for (const auto& p : r.parameters) {
    const double v =
        round_significant(get_tuned_field(options.settings, p.name), ts.significant_digits);
    set_tuned_field(start.settings, p.name, v);
    start.values.push_back(v);
  }
  start.settings.validate();
  start.scores = score_cases(cases, {start.settings}, options, ts.threads, options.stop)[0];
  if (options.stop && options.stop->load()) {
    r.interrupted = true;
    return r;
  }
  for (const auto& s : start.scores) r.bounds.push_back(secondary_bound(s, ts.objective));
  start.objective = tune_objective(start.scores, r.bounds, ts.objective);
  r.history.push_back(start);
  if (progress) progress(r);

  Eigen::VectorXd mean(d);
  for (int j = 0; j < d; ++j) mean[j] = to_unit(r.parameters[j], start.values[j]);
  detail::CmaEs es(mean, ts.initial_step, ts.seed);
  int left = ts.budget, generation = 0;
  while (left > 0) {
    ++generation;
    std::vector<Eigen::VectorXd> x = es.ask();
    const int take = std::min<int>(left, static_cast<int>(x.size()));
    std::vector<TuneCandidate> gen;
    std::vector<ControllerSettings> settings;
    for (int i = 0; i < take; ++i) {
      gen.push_back(candidate(x[i], generation));
      settings.push_back(gen.back().settings);
    }
    const auto scores = score_cases(cases, settings, options, ts.threads, options.stop);
    if (options.stop && options.stop->load()) {
      r.interrupted = true;
      break;
    }
    std::vector<double> f(x.size(), std::numeric_limits<double>::infinity());
    for (int i = 0; i < take; ++i) {
      gen[i].scores = scores[i];
      gen[i].objective = tune_objective(gen[i].scores, r.bounds, ts.objective);
      const Eigen::VectorXd clamped = x[i].cwiseMax(0.0).cwiseMin(1.0);
      f[i] = gen[i].objective + kOutsidePenalty * (x[i] - clamped).squaredNorm();
      r.history.push_back(gen[i]);
    }
    left -= take;
    if (take == static_cast<int>(x.size())) es.tell(x, f);
    if (progress) progress(r);
  }
  for (std::size_t i = 1; i < r.history.size(); ++i)
    if (r.history[i].objective < r.history[r.best].objective) r.best = static_cast<int>(i);
  return r;
}

void make_tune_cases(const std::vector<const RobotModel*>& train_robots,
                     const std::vector<TaskSpec>& train_tasks,
                     const std::vector<const RobotModel*>& holdout_robots,
                     const std::vector<TaskSpec>& holdout_tasks, std::vector<TuneCase>& train,
                     std::vector<TuneCase>& holdout) {
  const auto add = [](const std::vector<const RobotModel*>& rs, const std::vector<TaskSpec>& ts,
                      std::vector<TuneCase>& out, const std::vector<TuneCase>* exclude) {
    for (const RobotModel* r : rs)
      for (const TaskSpec& t : ts) {
        TuneCase c{r, t, r->name() + "/" + t.name, {}};
        const auto same = [&c](const TuneCase& o) { return o.label == c.label; };
        if (std::any_of(out.begin(), out.end(), same)) continue;
        if (exclude && std::any_of(exclude->begin(), exclude->end(), same)) continue;
        out.push_back(std::move(c));
      }
  };
  add(train_robots, train_tasks, train, nullptr);
  add(holdout_robots, train_tasks, holdout, &train);
  add(holdout_robots, holdout_tasks, holdout, &train);
  add(train_robots, holdout_tasks, holdout, &train);
}

TuneSetSummary summarise_scores(const std::vector<CaseScore>& s, const std::vector<double>& bounds,
                                const TuneObjective& o) {
  TuneSetSummary r;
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
  if (!s.empty()) r.objective = tune_objective(s, bounds, o);
  return r;
}

HoldoutScores score_holdout(const std::vector<TuneCase>& cases, const TuneResult& result,
                            const RunOptions& options, const TuneSettings& settings) {
  HoldoutScores h;
  if (cases.empty() || result.history.empty()) return h;
  const auto scores =
      score_cases(cases, {result.history[0].settings, result.history[result.best].settings},
                  options, settings.threads, options.stop);
  h.start = scores[0];
  h.tuned = scores[1];
  for (const CaseScore& s : h.start) h.bounds.push_back(secondary_bound(s, settings.objective));
  return h;
}

}  // namespace hmpc
