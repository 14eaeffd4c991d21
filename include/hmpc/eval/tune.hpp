#pragma once
/// \file tune.hpp
/// One tuning procedure for every controller (docs/tuning.md): CMA-ES over
/// the controller's free settings within documented ranges, every candidate
/// scored by the same objective on a set of (robot, task, disturbance seed)
/// cases run in closed loop on the plant RunOptions names (kinematic or
/// MuJoCo with its servo), the cases of a generation spread over worker threads.
/// The result depends on the seed and the inputs only, not on the number of
/// threads or their timing.
#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hmpc/eval/run.hpp"

namespace hmpc {

/// One searched setting: a field of ControllerSettings, its range and
/// whether the search is on log(value) (every range here spans decades).
struct TuneParameter {
  std::string name;  ///< the settings-file key (ControllerSettings field)
  double lo = 0, hi = 0;
  bool log_scale = true;
  std::string why;  ///< what the field trades, for docs/tuning.md and tune.json
};

/// The free settings of `kind` and their ranges. Shared by all three:
/// regularisation_accel_fraction, regularisation_velocity_fraction,
/// error_saturation, planner_weight; hmpc and mpc add (the term acts on
/// levels with N > 1) regularisation_jerk_time; mpc adds mpc_secondary_ratio. Horizon, dt,
/// tolerances and the limits are not free: they are the problem, not the
/// controller's tuning.
const std::vector<TuneParameter>& tune_parameters(ControllerKind kind);

/// `base` with `name` set to `value` (a TuneParameter name); throws
/// std::invalid_argument on an unknown name.
void set_tuned_field(ControllerSettings& base, const std::string& name, double value);
double get_tuned_field(const ControllerSettings& s, const std::string& name);

/// One closed loop of a candidate: what the objective reads.
struct CaseScore {
  bool completed = false;
  long violations = 0;       ///< position + velocity + acceleration steps
  double high_median = 0.0;  ///< median position error norm, m (the high priority)
  double high_max = 0.0;     ///< m
  double low_median = 0.0;   ///< median orientation error norm, rad (the low priority)
};

/// The objective's constants (docs/tuning.md, "Objective").
struct TuneObjective {
  /// A case's secondary median may be at most (1 + secondary_slack) times
  /// the start point's on the same case.
  double secondary_slack = 0.1;
  /// Per case not completed or with a violation: more than any error a
  /// completed run can have (its high-priority error stays under 1 cm, a
  /// few decades), so a feasible candidate always ranks first.
  double failure_penalty = 100.0;
  /// Per case over its secondary bound, < failure_penalty: the hierarchy
  /// gives up the secondary before the high priority, so a case completed
  /// over its bound ranks before a case lost; more than any spread of
  /// errors, so the bound stays a constraint among completed runs.
  double bound_penalty = 50.0;
  /// Per decade over the secondary bound, on top of bound_penalty, capped
  /// so that bound_penalty plus it stays below failure_penalty (at 90 % of
  /// their gap): among candidates over it, the nearer ranks better.
  double secondary_penalty = 10.0;
  double floor = 1e-9;  ///< m: errors below it count as it (log of 0)
  /// Throws std::invalid_argument naming the field: every constant finite
  /// and >= 0, floor > 0, bound_penalty < failure_penalty.
  void validate() const;
};

/// f = mean over cases of log10(max(high_median, floor))
///   + sum over cases of
///       failure_penalty [not completed or violations > 0]
///     + (bound_penalty + min(secondary_penalty log10(low_median / bound),
///                            0.9 (failure_penalty - bound_penalty))) [low_median > bound].
/// The penalties are summed, not averaged: one infeasible case costs more
/// than any spread of feasible errors, whatever the number of cases. Lower
/// is better; with every case feasible, 10^f is the geometric mean of the
/// high-priority medians (m). A non-finite error counts as 1e3. `bounds`
/// (rad, one per case, secondary_bound()). Throws std::invalid_argument when
/// the sizes differ or there is no case.
double tune_objective(const std::vector<CaseScore>& scores, const std::vector<double>& bounds,
                      const TuneObjective& objective);

/// A case's secondary bound from the start point's run of it, rad:
/// (1 + secondary_slack) max(low_median, floor) (a non-finite median counts as 1e3).
double secondary_bound(const CaseScore& start, const TuneObjective& objective);
/// Whether `s` is over `bound` (the same rule as tune_objective's).
bool over_secondary_bound(const CaseScore& s, double bound);

/// Throws std::invalid_argument (field "priorities") unless every phase of
/// `task` has exactly the position as its high priority, which the
/// objective scores as the high-priority error.
void check_tune_task(const TaskSpec& task);

/// A case: robot, task (already at its speed) and the disturbances' seed
/// of its run (the caller keeps the model alive).
struct TuneCase {
  const RobotModel* robot = nullptr;
  TaskSpec task;
  std::string label;  ///< "robot/task" (a case file's: "robot/task@speed"; "#seed" per run seed)
  /// PlantOptions::seed of this case's run (noise, model error); empty: the
  /// RunOptions' own.
  std::optional<unsigned> seed;
};

/// Runs `cases` with `settings` (one list per candidate, each case with its
/// candidate's settings) on `threads` workers; scores[candidate][case].
/// `stop`: polled, the runs end early when it is set (the scores are then
/// meaningless; the caller checks the flag). A run that throws: the first
/// such exception by (candidate, case) order is rethrown after every worker
/// has ended. Throws std::invalid_argument on a case without a robot or
/// threads < 1.
std::vector<std::vector<CaseScore>> score_cases(const std::vector<TuneCase>& cases,
                                                const std::vector<ControllerSettings>& settings,
                                                const RunOptions& options, int threads,
                                                const std::atomic<int>* stop = nullptr);

/// The training and held-out cases of a tuning: every training robot x
/// training task; held out, every pair of the union of the robots and of
/// the tasks that is not a training pair. A pair is named "robot/task"
/// (TuneCase::label); a pair named like one already listed (a robot or a
/// task given in both lists) is left out.
void make_tune_cases(const std::vector<const RobotModel*>& train_robots,
                     const std::vector<TaskSpec>& train_tasks,
                     const std::vector<const RobotModel*>& holdout_robots,
                     const std::vector<TaskSpec>& holdout_tasks, std::vector<TuneCase>& train,
                     std::vector<TuneCase>& holdout);

/// One candidate on a set of cases, summed up (tune.json): the objective,
/// the geometric means of the high medians (m) and of the secondary medians
/// (rad), and how many cases completed, had no violation, and kept their
/// secondary bound.
struct TuneSetSummary {
  double objective = 0, geomean_high = 0, geomean_low = 0;
  int cases = 0, completed = 0, clean = 0, within_bound = 0;
};
TuneSetSummary summarise_scores(const std::vector<CaseScore>& scores,
                                const std::vector<double>& bounds, const TuneObjective& objective);

struct TuneSettings {
  int budget = 48;             ///< candidates evaluated after the start point, >= 0
  std::uint64_t seed = 1;      ///< CMA-ES's sampling
  double initial_step = 0.25;  ///< CMA-ES sigma_0, in the unit cube of the ranges
  int threads = 2;             ///< worker threads, >= 1
  /// Digits kept of every candidate value: what is evaluated is what a
  /// settings file can hold, so a written result reproduces exactly.
  int significant_digits = 4;
  TuneObjective objective;
  void validate() const;  ///< throws std::invalid_argument naming the field
};

struct TuneCandidate {
  ControllerSettings settings;
  std::vector<double> values;  ///< one per tune_parameters(kind) entry
  std::vector<CaseScore> scores;
  double objective = 0.0;
  int generation = 0;  ///< 0: the start point
};

struct TuneResult {
  ControllerKind controller = ControllerKind::Hmpc;
  std::vector<TuneParameter> parameters;
  std::vector<double> bounds;          ///< rad, per case: the secondary bounds
  std::vector<TuneCandidate> history;  ///< in evaluation order, the start first
  int best = 0;                        ///< index into history
  bool interrupted = false;
};

/// A tuning's start point and best candidate on cases it did not see: their
/// scores, and each case's secondary bound from the start point's run
/// (secondary_bound(), as for the training cases).
struct HoldoutScores {
  std::vector<CaseScore> start, tuned;
  std::vector<double> bounds;  ///< rad, per case
};
HoldoutScores score_holdout(const std::vector<TuneCase>& cases, const TuneResult& result,
                            const RunOptions& options, const TuneSettings& settings);

/// Progress: called on the calling thread after each generation with the
/// candidates evaluated so far.
using TuneProgress = std::function<void(const TuneResult&)>;

/// CMA-ES from `options.settings` (the start point, rounded like every
/// candidate, and the bounds' source), minimising tune_objective on `cases`
/// with `options.controller`. Runs 1 + settings.budget candidates. Throws
/// std::invalid_argument on bad settings or options, no case, a case with a
/// null robot or a task check_tune_task() refuses, and a start labelled
/// Preset::Paper with budget > 0 (the preset forces fields tune searches).
/// When `options.stop` ends it early, `interrupted` is set and `history`
/// holds what finished (empty if the start point did not).
TuneResult tune(const std::vector<TuneCase>& cases, const RunOptions& options,
                const TuneSettings& settings, const TuneProgress& progress = {});

}  // namespace hmpc
