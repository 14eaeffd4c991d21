#pragma once
// The controllers' planner (private header; ControllerSettings::
// planner_horizon, docs/formulation.md, "Planner"): a receding plan of the
// joint motion over seconds, which the levels' costs pull toward
// (cost.hpp, build_cost).
//
// Every planner_period it solves, from the state the controller plans
// from (PlannerSettings::mode: inside the step that is due, or in bounded
// slices after the commands of the periods until its handover), the
// trajectory optimiser's problem (hmpc/planning/
// trajectory_optimizer.hpp, as the oracle's, docs/oracle.md) over the next
// planner_horizon seconds on knots planner_dt apart: the kinematic plant's
// double integrator under the controller's joint limits, the pose residuals
// re-linearised along the plan, the secondary directions weighed
// planner_secondary_weight. It runs at most planner_iterations subproblems,
// warm-started from the last plan shifted to the new start. Between
// replannings the plans are sampled at the control steps: over
// planner_period after a replanning the targets move from the last plan to
// the new one along a smoothstep, and the pull's weight linearly from the
// last plan's to the new one's (PlannerSettings::weight: how well
// the plan keeps the task).
//
// Everything it writes into is sized at construction: update() and work()
// do not allocate.
#include "hmpc/control/settings.hpp"
#include "hmpc/planning/trajectory_optimizer.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/task/trajectory.hpp"

namespace hmpc::detail {

/// The plan sampled along a level's horizon: column k - 1 is the planned
/// joint position (rad) and velocity (rad/s) at t + k dt, k = 1..N_max.
/// valid is false while there is no plan (planner off, or the last
/// replanning threw): the levels then add no pull. weight in [0, 1]: the
/// factor of the pull (planner_weight) at this step, from how well the plan
/// keeps the task (Planner::update).
struct PlanTargets {
  Matrix q, v;  ///< nv x N_max
  bool valid = false;
  double weight = 0.0;
};

class Planner {
 public:
  /// Off (enabled() false) when settings.planner.horizon is 0. `limits`:
  /// the controller's (tightened) limits; N_max: the longest level horizon.
  Planner(const RobotModel& model, const JointLimits& limits, const ControllerSettings& settings,
          int N_max);

  // start_ points into guess_: not copyable.
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  bool enabled() const { return enabled_; }

  /// Before the levels, every control step: (q, v) the state the
  /// controller plans from at time t (s), sizes nv. PlannerMode::InStep:
  /// replan when due (the first call, planner_period after the last
  /// replanning, or t earlier than it) from (q, v) clipped into the limits.
  /// PlannerMode::Sliced: hand the replanning in progress over when its
  /// time has come (latency() periods after it was scheduled; unfinished,
  /// it is interrupted) and schedule the next one from (q, v) at t
  /// (begin_from()); the first call, or t earlier than the last handover,
  /// schedules one without handing anything over. Then sample the plan in
  /// effect at t + k dt into targets(). Never throws: a replanning that
  /// fails leaves targets() invalid.
  void update(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
              const TaskReference& reference) noexcept;

  /// PlannerMode::Sliced, after the step's command: one slice of the
  /// replanning in progress, at most planner_slice_work units of work (its
  /// begin, the first guess's rollout and evaluation, is one). Nothing in
  /// the other mode, or when there is nothing left to do. Never throws.
  void work(const TaskReference& reference) noexcept;

  /// Forget the plan: the next update() replans from rest of the guess.
  void reset() noexcept;

  const PlanTargets& targets() const { return targets_; }

  /// Replannings begun since construction (those that threw included).
  long replannings() const { return replannings_; }
  /// PlannerMode::Sliced: replannings handed over before they were final.
  long truncated() const { return truncated_; }
  /// PlannerMode::Sliced: periods from a replanning's begin to its
  /// handover, round(planner_period / dt) >= 1; 0 in the other mode.
  int latency() const { return latency_; }

 private:
  void replan(double t, const TaskReference& reference);
  /// The last plan's accelerations at the knots of a plan from t (guess_).
  void shift_guess(double t);
  /// The plan just computed (next_plan_, its knots from t0) becomes the plan
  /// in effect at t; from t the targets and the pull's weight move from the
  /// last plan's to its own.
  void install(double t0, double t);
  /// Sliced: the replanning scheduled at t starts (PlannerSettings::start)
  /// from the plan in effect sampled at its handover t + latency() dt, its
  /// knots from there, or (PlanStartMode::State, or without a plan) from
  /// the state (q, v) at t, its knots from t; clipped into the limits.
  void begin_from(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v);
  void sample(double t);
  /// The targets in effect at time t (the blend of the last plan and the
  /// new one at t), sampled at t_sample, into q, v (nv; not q_old_,
  /// v_old_, its scratch); false without a plan.
  bool target_at(double t, double t_sample, Eigen::Ref<Vector> q, Eigen::Ref<Vector> v);
  /// How far t is into the move from the last plan to the new one: (t -
  /// t_switch_) / planner_period, clamped to [0, 1].
  double progress(double t) const;
  /// The pull's weight at t: from weight_from_ at the last replanning to
  /// weight_to_ over planner_period, linearly.
  double weight_at(double t) const;
  /// `plan` (knots from t0, s) at time t: q, v (nv).
  void at(const TrajectoryPlan& plan, double t0, double t, Eigen::Ref<Vector> q,
          Eigen::Ref<Vector> v) const;

  RobotModel model_;
  JointLimits limits_;
  double dt_ = 0.0;          ///< the control period, s
  PlannerSettings planner_;  ///< the controller's planner settings
  bool enabled_ = false;
  int knots_ = 0;      ///< K + 1 knots of the plan
  double step_ = 0.0;  ///< planner_dt, s
  PlanSettings optimizer_;
  std::unique_ptr<PlanWorkspace> workspace_;  ///< null while disabled
  TrajectoryPlan plan_;                       ///< nv x knots_: t_plan_ + i step_, i = 0..K
  double t_plan_ = 0.0;
  bool have_plan_ = false;
  /// The replanning's start: the secondary weight and the band are set once
  /// (at construction), t0, q0, v0 (inside the limits) at each replanning.
  PlanStart start_;
  /// nv x knots_: the last plan's accelerations shifted to the new start
  /// (zero without one); the optimiser clips it into the viable box.
  Matrix guess_;
  PlanTargets targets_;
  long replannings_ = 0, truncated_ = 0;
  double weight_from_ = 0.0, weight_to_ = 0.0;
  /// No finite plan was installed since construction or reset(): the next one's
  /// pull starts at its full weight (no ramp from a plan that never was).
  bool first_plan_ = true;
  /// The plan before the last replanning (from t_old_), which the targets
  /// leave over planner_period; q_old_, v_old_: nv scratch.
  TrajectoryPlan old_plan_;
  double t_old_ = 0.0;
  bool have_old_ = false;
  Vector q_old_, v_old_;
  /// When the move from the last plan to the new one began (s): the new
  /// plan's first knot (InStep) or its handover (Sliced).
  double t_switch_ = 0.0;
  // PlannerMode::Sliced: the replanning in progress, into next_plan_, from
  // its start at t_start_ (s), handed over at t_next_ (s). scheduled_: one
  // is in progress; begun_: its begin() ran (else the next work() begins
  // it); failed_: that threw.
  int latency_ = 0;
  TrajectoryPlan next_plan_;
  double t_next_ = 0.0, t_start_ = 0.0;
  bool scheduled_ = false, begun_ = false, failed_ = false;
};

}  // namespace hmpc::detail
