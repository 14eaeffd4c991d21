#pragma once
/// \file oracle.hpp
/// The oracle: the best tracking of a task's high-priority directions that
/// any controller could achieve on the kinematic plant, computed offline
/// with the whole reference known (docs/oracle.md).
///
/// It optimises the whole run at once: joint states (q_k, v_k), k = 1..K,
/// of the plant's double integrator from the robot's home at rest,
///   q_{k+1} = q_k + dt v_k + dt^2/2 a_k,   v_{k+1} = v_k + dt a_k,
/// under the robot's position, velocity and acceleration limits at every
/// step (the same limits and dt as the controllers), minimising
///   F = sum_k |W_p S_k (p(q_k) - p_ref(t_k))|^2 + |W_o S_k log(R(q_k) R_ref(t_k)^T)|^2
///       + rho sum_k |a_k / a_max|^2,
/// S_k the high-priority directions of the phase at t_k = k dt, W_p = 1 /
/// position_scale, W_o = 1 / orientation_scale. Method: sequential convex
/// programming (a trust-region Gauss-Newton): the pose residuals are
/// linearised along the current trajectory, the convex subproblem (a
/// box-constrained linear-quadratic problem: a primal-dual interior-point
/// method with Riccati recursions, O(K nv^3) per Newton step) is solved
/// inside a trust region on q, and the step is kept only when the true F
/// decreases. Every iterate keeps
/// the limits and the dynamics exactly; F never increases. The optimum is
/// local: the start is the robot held at home.
#include <atomic>
#include <memory>
#include <string>

#include "hmpc/common.hpp"
#include "hmpc/control/controller.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/task/trajectory.hpp"

namespace hmpc {

/// The oracle's settings. validate() throws std::invalid_argument naming
/// the field.
struct OracleSettings {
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

enum class OracleStatus {
  Converged,  ///< F below absolute_tolerance x K, or a step gained less than relative_tolerance x F
  TrustRegion,    ///< the trust region shrank below min_trust_region
  MaxIterations,  ///< max_iterations QPs solved
  QpFailed,       ///< a QP failed at the first iteration: the plan holds home
  Interrupted,    ///< the stop flag was raised: the plan is the last accepted one
};
const char* to_string(OracleStatus s);

/// How the plan was found.
struct OracleInfo {
  OracleStatus status = OracleStatus::MaxIterations;
  int iterations = 0;       ///< QPs solved
  int accepted = 0;         ///< steps kept
  int qp_failures = 0;      ///< subproblems without a finite answer (the trust region shrank)
  int qp_inexact = 0;       ///< subproblems stopped short of qp_tolerance (their answer was tried)
  double initial_cost = 0;  ///< F of the start (home held)
  double cost = 0;          ///< F of the plan
  double plan_seconds = 0;  ///< wall time of plan_oracle, s
};

/// The planned run: column k is step k (t = k dt), k = 0..steps-1. q, v:
/// nv x steps (rad, rad/s; column 0 the home at rest); a: nv x steps,
/// rad/s^2, a(:, k) takes the state from column k to column k+1 (the last
/// column is zero).
struct OraclePlan {
  Matrix q, v, a;
  OracleInfo info;
};

/// Plan `steps` periods of `dt` s of `reference` (anchored at the home pose)
/// on `model` within `limits` (sizes nv; the home must lie inside). Throws
/// std::invalid_argument on bad settings, steps < 2, a wrong-sized limit or
/// a plan whose storage (about 8 steps (14 nv^2 + 40 nv) bytes) would exceed
/// 4 GiB; numerical outcomes are in OraclePlan::info. Allocates (offline).
/// `stop` (may be null) is polled once per iteration: nonzero ends the
/// planning with OracleStatus::Interrupted.
OraclePlan plan_oracle(const RobotModel& model, const TaskReference& reference,
                       const JointLimits& limits, double dt, int steps,
                       const OracleSettings& settings = {}, const std::atomic<int>* stop = nullptr);

/// A Controller that replays `plan`: step(t, ...) returns plan.a's column
/// round(t / dt) (the last column after the plan's end), whatever the
/// measured state, with status Ok; a non-finite or wrong-sized state is
/// RejectedState, as for the controllers. Its predictions are the plan's
/// next N_h (high) and N_l (applied) steps. `settings` gives dt, N_h, N_l
/// (validated). No allocation in step().
std::unique_ptr<Controller> make_oracle_controller(OraclePlan plan,
                                                   const ControllerSettings& settings);

}  // namespace hmpc
