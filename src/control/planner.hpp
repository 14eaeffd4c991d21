#pragma once
// The controllers' planner (private header; ControllerSettings::
// planner_horizon, docs/formulation.md, "Planner"): a receding plan of the
// joint motion over seconds, which the levels' costs pull toward
// (cost.hpp, build_cost).
//
// Every planner_period it solves, from the state the controller plans
// from, the trajectory optimiser's problem (hmpc/planning/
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
// Everything it writes into is sized at construction: update() does not
// allocate.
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

  /// Replan when due (the first call, planner_period after the last
  /// replanning, or t earlier than it), then sample the plan at t + k dt
  /// into targets(). (q, v): the state the controller plans from at time t
  /// (s), sizes nv; clipped into the limits as the plan's start. Never
  /// throws: a replanning that fails leaves targets() invalid.
  void update(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
              const TaskReference& reference) noexcept;

  /// Forget the plan: the next update() replans from rest of the guess.
  void reset() noexcept;

  const PlanTargets& targets() const { return targets_; }

  /// Replannings since construction (those that threw included).
  long replannings() const { return replannings_; }

 private:
  void replan(double t, const TaskReference& reference);
  void sample(double t);
  /// How far t is into the move from the last plan to the new one: (t -
  /// t_plan_) / planner_period, clamped to [0, 1].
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
  /// (zero without one); plan_from clips it into the viable box.
  Matrix guess_;
  PlanTargets targets_;
  long replannings_ = 0;
  double weight_from_ = 0.0, weight_to_ = 0.0;
  /// The plan before the last replanning (from t_old_), which the targets
  /// leave over planner_period; q_old_, v_old_: nv scratch.
  TrajectoryPlan old_plan_;
  double t_old_ = 0.0;
  bool have_old_ = false;
  Vector q_old_, v_old_;
};

}  // namespace hmpc::detail
