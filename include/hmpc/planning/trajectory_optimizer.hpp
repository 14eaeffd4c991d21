#pragma once
/// \file trajectory_optimizer.hpp
/// The trajectory optimiser below the controllers and the evaluation: the
/// controllers' planner (ControllerSettings::planner) replans with it over
/// seconds, and the oracle (hmpc/eval/oracle.hpp) plans a whole run with it.
///
/// It optimises joint states (q_k, v_k), k = 1..K, of the kinematic plant's
/// double integrator from a start (q0, v0),
///   q_{k+1} = q_k + dt v_k + dt^2/2 a_k,   v_{k+1} = v_k + dt a_k,
/// under position, velocity and acceleration limits at every step,
/// minimising
///   F = sum_k |W_p S_k (p(q_k) - p_ref(t_k))|^2 + |W_o S_k log(R(q_k) R_ref(t_k)^T)|^2
///       + rho sum_k |a_k / a_max|^2   (+ the secondary directions and a band, PlanStart),
/// S_k the high-priority directions of the phase at t_k = t0 + k dt, W_p = 1 /
/// position_scale, W_o = 1 / orientation_scale. Method: sequential convex
/// programming (a trust-region Gauss-Newton): the pose residuals are
/// linearised along the current trajectory, the convex subproblem (a
/// box-constrained linear-quadratic problem: a primal-dual interior-point
/// method with Riccati recursions, O(K nv^3) per Newton step) is solved
/// inside a trust region on q, and the step is kept only when the true F
/// decreases. Every iterate keeps the limits and the dynamics exactly; F
/// never increases. The optimum is local.
#include <atomic>
#include <memory>

#include "hmpc/common.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/task/trajectory.hpp"

namespace hmpc {

/// Most memory one plan may use, bytes (docs/oracle.md): the Riccati
/// factorisation keeps O(steps nv^2) doubles.
inline constexpr double kMaxPlanBytes = 4.0 * (1ull << 30);

/// The optimiser's settings (the oracle's defaults: hmpc/eval/oracle.hpp;
/// the controllers' planner overrides acceleration_weight). validate()
/// throws std::invalid_argument naming the field.
struct PlanSettings {
  int max_iterations = 60;           ///< SCP iterations (QP solves), >= 1
  double trust_region = 0.25;        ///< rad: first bound on |q_k - qbar_k|_inf, > 0
  double min_trust_region = 1e-7;    ///< rad: stop when the bound shrinks below, > 0
  double relative_tolerance = 1e-6;  ///< stop when an accepted step gains less than this x F
  /// Stop when F falls below this x K (K = steps - 1): an RMS residual of
  /// 3e-5 x the scales, 0.3 um at the default position scale.
  double absolute_tolerance = 1e-9;
  double acceleration_weight = 1e-8;  ///< rho, > 0: keeps the null-space motion unique
  /// m and rad: a residual of this size costs 1 (the run's completion tolerances).
  double position_scale = 0.01, orientation_scale = 0.1;
  /// The subproblems' stopping tolerance: complementarity and the box
  /// residuals (rad, rad/s, rad/s^2) below it, the reduced gradient below
  /// it x max(1, |gradient|_inf).
  double qp_tolerance = 1e-9;
  void validate() const;
};

enum class PlanStatus {
  Converged,  ///< F below absolute_tolerance x K, or a step gained less than relative_tolerance x F
  TrustRegion,    ///< the trust region shrank below min_trust_region
  MaxIterations,  ///< max_iterations QPs solved
  QpFailed,       ///< a QP failed at the first iteration: the plan holds home
  Interrupted,    ///< the stop flag was raised: the plan is the last accepted one
};
const char* to_string(PlanStatus s);

/// How the plan was found.
struct PlanInfo {
  PlanStatus status = PlanStatus::MaxIterations;
  int iterations = 0;       ///< QPs solved
  int accepted = 0;         ///< steps kept
  int qp_failures = 0;      ///< subproblems without a finite answer (the trust region shrank)
  int qp_inexact = 0;       ///< subproblems stopped short of qp_tolerance (their answer was tried)
  double initial_cost = 0;  ///< F of the start (home held)
  double cost = 0;          ///< F of the plan
  double plan_seconds = 0;  ///< wall time of the planning, s
};

/// A planned motion: column k is step k (t = t0 + k dt), k = 0..steps-1. q,
/// v: nv x steps (rad, rad/s; column 0 the start); a: nv x steps, rad/s^2,
/// a(:, k) takes the state from column k to column k+1 (the last column is
/// zero).
struct TrajectoryPlan {
  Matrix q, v, a;
  PlanInfo info;
};

/// Throws std::invalid_argument before anything is planned or allocated:
/// bad settings, steps < 2, dt, limits (sizes nv, finite, positive
/// ranges), a plan larger than kMaxPlanBytes, a home outside the position
/// limits.
void check_plan(const RobotModel& model, const JointLimits& limits, double dt, int steps,
                const PlanSettings& settings);

/// Where a plan starts: time t0 (s; step k samples the reference at t0 + k
/// dt), state (q0, v0) (nv, rad and rad/s, inside the limits), an optional
/// first guess of the accelerations (nv x steps, rad/s^2; clipped, knot by
/// knot along its rollout, into the viable box of hmpc/control/safety.hpp,
/// so that from a viable start it keeps the limits: a plan that touches a
/// limit, shifted to a start a little off it, would otherwise leave them and
/// give the SCP nothing to accept; dropped if it still leaves them) and the
/// secondary directions' weight
/// relative to the high ones (0: the oracle's cost); and a band (nv, rad)
/// whose outside costs band_weight (1/rad^2) times the squared distance to
/// it, per joint and step (empty or 0: none).
struct PlanStart {
  double t0 = 0.0;
  Vector q0, v0;
  const Matrix* a_guess = nullptr;
  double secondary_weight = 0.0;
  Vector band_lo, band_hi;
  double band_weight = 0.0;
};

/// The scratch of plan_from for plans of `steps` knots (>= 2) of an
/// nv-joint model, sized at construction (which allocates about 8 steps
/// (11 nv^2 + 109 nv + 64) bytes, as check_plan counts). Keeps a reference
/// to `model`, which must outlive it.
class PlanWorkspace {
 public:
  PlanWorkspace(const RobotModel& model, int steps);
  ~PlanWorkspace();
  PlanWorkspace(const PlanWorkspace&) = delete;
  PlanWorkspace& operator=(const PlanWorkspace&) = delete;

  int nv() const { return nv_; }
  int steps() const { return steps_; }

  /// plan_from in slices of bounded work, for a caller that spreads one
  /// optimisation over several calls (the controllers' planner: one slice
  /// per control period). begin() checks nothing (plan_from's contract),
  /// rolls the guess out and evaluates it: one unit of work. advance(budget)
  /// runs at most `budget` more units and returns true once the plan is
  /// final (plan.info set, active() false). A unit is one pass along the
  /// plan's knots: an evaluation of the residuals (with their Jacobians or
  /// without), the build of a subproblem, or one interior-point iteration of
  /// it. begin() then advance() until it returns true gives plan_from's
  /// plan exactly, however the budget is split. While active(), `plan`
  /// holds the last accepted iterate (within the limits, its cost never
  /// above the guess's) and plan.info is incomplete; reference, limits,
  /// settings, start and plan must stay alive and unchanged. Neither
  /// allocates when plan has the workspace's sizes.
  void begin(const TaskReference& reference, const JointLimits& limits, double dt,
             const PlanSettings& settings, const PlanStart& start, TrajectoryPlan& plan);
  bool advance(long budget, const std::atomic<int>* stop = nullptr);
  /// End an active optimisation now: the plan is the last accepted
  /// iterate, its status PlanStatus::Interrupted.
  void interrupt();
  bool active() const;
  /// Units of work since the last begin().
  long work() const;

  struct Impl;  // trajectory_optimizer.cpp

 private:
  int nv_, steps_;
  std::unique_ptr<Impl> impl_;
};

/// The optimiser from `start`, without check_plan's checks (the caller's:
/// sizes, limits, memory), over
/// workspace.steps() knots of dt s, into `plan` (q, v, a: nv x steps, rad,
/// rad/s, rad/s^2; resized only if their sizes differ). workspace.nv() must
/// be model.nv(). With `plan` already of those sizes, and a reference whose
/// sample() does not allocate, it allocates nothing.
void plan_from(const RobotModel& model, const TaskReference& reference, const JointLimits& limits,
               double dt, const PlanSettings& settings, const PlanStart& start,
               PlanWorkspace& workspace, TrajectoryPlan& plan,
               const std::atomic<int>* stop = nullptr);

/// The same with a workspace of its own and a fresh plan: allocates.
TrajectoryPlan plan_from(const RobotModel& model, const TaskReference& reference,
                         const JointLimits& limits, double dt, int steps,
                         const PlanSettings& settings, const PlanStart& start,
                         const std::atomic<int>* stop = nullptr);

}  // namespace hmpc
