#pragma once
// One MPC level of the controllers (private header), split as Pinocchio
// splits Model and Data:
//   LevelModel  what is constant: dimensions, weights, joint maps, the
//               regularisation Hessian (built once from robot and settings);
//   LevelData   what one control step writes: targets, weights, the QP, and
//               the scratch of the builds (sized once from the model);
//   Horizon     the condensed prediction (prediction.hpp), owned by the
//               controller and read by every level built along it;
//   Level       a model, its data and its QP solver.
// The builds are free functions of (const LevelModel&, LevelData&, inputs):
// cost.hpp (targets, weights, H and g) and constraints.hpp (joint rows, first
// input box, priority rows). None allocates after construction.
//
// QP of a level over a (N nv, rad/s^2), docs/formulation.md section 3:
//   min 1/2 a' H a + g' a,  H = G' W G + R_a + Sv' R_v Sv + D' R_j D
//   s.t. box |a_k| <= a_max, a_0 in [a0_lb, a0_ub]; joint rows q_k, v_k
//        (k = 1..N) within the limits; hmpc's low level also the priority
//        rows on the high directions' pose errors.
#include <Eigen/Cholesky>
#include <array>
#include <memory>
#include <vector>

#include "hmpc/control/settings.hpp"
#include "hmpc/qp/qp.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/task/trajectory.hpp"
#include "planner.hpp"
#include "prediction.hpp"

namespace hmpc::detail {

/// Which task rows a level puts in its cost.
enum class LevelRole {
  High,      ///< the high-priority directions (hmpc's high level and refinement, hqp's high)
  Low,       ///< the secondary ones (and the high ones with low_level_keeps_high_cost)
  Weighted,  ///< all, secondary ones scaled by mpc_secondary_ratio (mpc)
};

/// The constant part of a level.
struct LevelModel {
  LevelModel(const RobotModel& robot, const ControllerSettings& settings, int N, LevelRole role,
             bool priority_rows);

  JointLimits limits;
  /// The settings a level reads (ControllerSettings' components of the same
  /// names): the period (s), the task rows' costs, the regularisation, the
  /// limit margin, the hierarchy's priority rows; the pull's time constant
  /// (PlannerSettings::dt, s).
  double dt;
  TaskCostSettings task;
  RegularisationSettings regularisation;
  LimitMarginSettings limit_margin;
  HierarchySettings hierarchy;
  /// The stated measurement noise (ArmInterfaceSettings: position_noise,
  /// rad; velocity_noise, rad/s; margin_sigmas), which bounds the priority
  /// rows' room (set_priority).
  double noise_q, noise_v, noise_sigmas;
  double planner_dt;
  int N, nv, n;  ///< horizon (steps), joints, decision size N nv
  int m_joint;   ///< joint rows: 2 N nv (positions, then velocities)
  int m;         ///< all rows: m_joint, plus 6 N priority rows
  LevelRole role;
  bool priority_rows;

  /// Per-joint weights (nv) of |a|^2, |v|^2 and |a_k - a_{k-1}|^2 (each
  /// 1/scale^2: docs/formulation.md, section 3).
  Vector ra, rv, rj;
  Matrix Sq, Sv;    ///< n x n: q_k - q_free_k, v_k - v0 as functions of a (rows k = 1..N)
  RowMatrix H_reg;  ///< n x n: R_a + Sv' R_v Sv + D' R_j D (qp.H's storage order)
  /// Limit margin (LimitMarginSettings::fraction): the full
  /// weight of the term (1/rad^2, 0 on High levels and when off), the band
  /// edges (nv, rad: a joint below band_lo or above band_hi is in the band)
  /// and the depth over which the weight ramps up from 0 (nv, rad: half the
  /// band's width).
  double wm = 0.0;
  Vector lookahead;  ///< nv, s: the term is on q_k,i + lookahead_i v_k,i
  Vector band_lo, band_hi, band_ramp;
  /// The pull toward the planner's plan (PlannerSettings::horizon;
  /// empty when off): per joint the weight planner_weight R_v (nv), and
  /// C = Sv + Sq / planner_dt (n x n), the map from a to the pull's residual
  /// s_k = (v_k - v_plan,k) + (q_k - q_plan,k) / planner_dt, and H_plan =
  /// C' W C (n x n, qp.H's storage order), which build_cost scales by the
  /// plan's weight (PlanTargets::weight) at each step.
  Vector w_plan;
  Matrix C_plan;
  RowMatrix H_plan;
};

/// What a step writes; sized from a LevelModel.
struct LevelData {
  explicit LevelData(const LevelModel& model);

  Vector yref;  ///< 12 N: targets (pose, vel per step), saturated
  /// 2 N: per step, the factor error_saturation shortened the position
  /// error by, then the orientation error's (1 = not saturated).
  Vector sat_scale;
  Vector w;                                    ///< 12 N: row weights (0 = not in the cost)
  Vector residual;                             ///< 12 N: y0 - yref
  std::vector<std::array<bool, 6>> high_mask;  ///< N: directions of priority per step
  std::vector<int> phase;                      ///< N: task phase of each step's sample
  Vector q_free, v_free;                       ///< n: joint positions / velocities at a = 0
  QpProblem qp;

  // Scratch of the builds.
  Matrix Hs;              ///< n x n: G' W G, lower triangle
  Matrix Gs;              ///< 12 x n: sqrt(W) rows of one step
  RowMatrix Gr;           ///< the same, row-major (cost.cpp's kernel)
  Vector rs;              ///< 12: sqrt(W) residual of one step
  Matrix Mp, Ma, Mb, Mc;  ///< nv x nv: J'WpJ, J'WvJ, J'WvJd, Jd'WvJd
  Matrix6x WJ;            ///< 6 x nv
  Vector w_add;           ///< 12 N: rows weighted here and not by the base level
  Vector qb, vb;          ///< nv: braking rollout
  // The damping's target velocity (ControllerSettings::
  // regularisation_velocity_feedforward), one step at a time.
  Matrix Mff;                 ///< nv x nv: J' W J + R_v M of one step
  Vector bff, vff, vff_sum;   ///< nv: J' W xdot_ref; qdot_ff,k; sum_{k' >= k} qdot_ff,k'
  Eigen::LLT<Matrix> llt_ff;  ///< factor of Mff (sized nv)
  /// The plan the pull aims at (the controller's planner; null: none), and
  /// W s_free (n), the weighted residual of the free response.
  const PlanTargets* plan = nullptr;
  Vector s_plan;
};

/// A level: its model, data and QP solver. The build steps in the order a
/// step calls them (each documented in cost.hpp / constraints.hpp):
/// build_constraints, then build_targets (or take_targets), then build_cost
/// (or build_cost_on); set_priority after pose_errors; then solve.
class Level {
 public:
  Level(const RobotModel& robot, const ControllerSettings& settings, int N, LevelRole role,
        bool priority_rows, const QpSolverFactory& make_solver);

  const LevelModel& model() const { return model_; }
  const LevelData& data() const { return data_; }
  int N() const { return model_.N; }
  const QpProblem& problem() const { return data_.qp; }

  /// Every build step along h (built for this level's N) from the measured
  /// state q0, v0 (nv), R0 (ee rotation, world), the first-input box
  /// [a0_lb, a0_ub] and the acceleration applied over the last period a_prev
  /// (nv, rad/s^2); reference sampled at t + k dt, k = 1..N.
  void build(const Horizon& h, double t, const Eigen::Ref<const Vector>& q0,
             const Eigen::Ref<const Vector>& v0, const Matrix3& R0, const TaskReference& reference,
             const Eigen::Ref<const Vector>& a0_lb, const Eigen::Ref<const Vector>& a0_ub,
             const Eigen::Ref<const Vector>& a_prev);
  void build_constraints(const Horizon& h, const Eigen::Ref<const Vector>& q0,
                         const Eigen::Ref<const Vector>& v0, const Eigen::Ref<const Vector>& a0_lb,
                         const Eigen::Ref<const Vector>& a0_ub);
  void build_targets(const Horizon& h, double t, const TaskReference& reference, const Matrix3& R0);
  void take_targets(const Level& base, const TaskReference& reference);
  void build_cost(const Horizon& h, const Eigen::Ref<const Vector>& a_prev);
  void build_cost_on(const Level& base, const Horizon& h, const Eigen::Ref<const Vector>& a_prev);
  void pose_errors(const Horizon& h, const Eigen::Ref<const Vector>& a, Eigen::Ref<Vector> e) const;
  void set_priority(const Horizon& h, const Eigen::Ref<const Vector>& e_star);

  QpStatus solve() noexcept;
  const Vector& solution() const { return result_.x; }
  int iterations() const { return result_.iterations; }
  void reset() noexcept { solver_->reset(); }
  /// The time its solves must end by (QpSolver::set_deadline).
  void set_deadline(std::chrono::steady_clock::time_point t) noexcept { solver_->set_deadline(t); }
  /// The planner's targets this level's cost pulls toward (null: none;
  /// the pointee must outlive the level and hold >= N columns).
  void set_plan(const PlanTargets* plan) noexcept { data_.plan = plan; }

 private:
  LevelModel model_;
  LevelData data_;
  std::unique_ptr<QpSolver> solver_;
  QpResult result_;
};

}  // namespace hmpc::detail
