#pragma once
// One MPC level, condensed over the joint accelerations (private header).
//
// Decision: a = [a_0; ...; a_{N-1}] (N*nv, rad/s^2). The joint double
// integrator q_{k+1} = q_k + v_k dt + a_k dt^2/2, v_{k+1} = v_k + a_k dt
// ties qdot and qddot together, so u_k = [v_k; a_k] can never contradict
// itself (paper-notes 2). The task-space prediction is the paper's
// recursion x_{k+1} = x_k + B_e B_kin(q_k, v_k) u_k (eq. 4) written in the
// tangent space (paper-notes 1, 7):
//   pose_{k+1} = pose_k + J_k dq_k,            dq_k = v_k dt + a_k dt^2/2
//   vel_{k+1}  = vel_k + dt (Jdot_k v_k + J_k a_k)
// where pose = [p; phi], phi the rotation vector of R R_0^T (world axes),
// and (J_k, Jdot_k) the model at step k: all equal to the current one for
// a fixed linearisation (high level, mpc, hqp), or evaluated along the high
// level's predicted joint trajectory (hmpc's low level).
// See docs/formulation.md for the condensed matrices.
#include <array>
#include <memory>
#include <vector>

#include "hmpc/control/settings.hpp"
#include "hmpc/qp/qp.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/task/trajectory.hpp"

namespace hmpc::detail {

/// Which task rows a level puts in its cost.
enum class LevelRole { High, Low, Weighted };

class LevelQp {
 public:
  LevelQp(const RobotModel& model, const ControllerSettings& settings, int N, LevelRole role,
          bool priority_rows, const QpSolverFactory& make_solver);

  int N() const { return N_; }
  int nv() const { return nv_; }
  /// The model along the horizon, k = 0..N-1 (written by the caller).
  Matrix6x& J(int k) { return J_[k]; }
  Matrix6x& Jdot(int k) { return Jd_[k]; }
  const Matrix6x& J(int k) const { return J_[k]; }
  const Matrix6x& Jdot(int k) const { return Jd_[k]; }

  /// Condensed prediction and cost from the measured state and the model
  /// sequence; references sampled at t + k dt, k = 1..N. The first input is
  /// boxed by [a0_lb, a0_ub] (viable bounds of the measured state).
  void build(double t, const Eigen::Ref<const Vector>& q0, const Eigen::Ref<const Vector>& v0,
             const Vector3& p0, const Matrix3& R0, const TaskReference& reference,
             const Eigen::Ref<const Vector>& a0_lb, const Eigen::Ref<const Vector>& a0_ub);

  /// The same build, reusing `base`: a level built just before with the same
  /// N, model sequence (J, Jdot), state, reference, a0 box, previous
  /// acceleration and settings, whose cost rows are a subset of this one's
  /// with the same weights (hmpc's refinement under its low level, which
  /// keeps the high-priority cost: low_level_keeps_high_cost). Then
  ///   H = H_base + G^T W_add G,   g = g_base + G^T W_add (y0 - yref),
  /// W_add the rows this level weights and base does not; prediction, free
  /// response and joint rows are copied. Where the rows do not nest (other
  /// weights, other targets) it is build() from the copied prediction.
  void build_on(const LevelQp& base, double t, const Eigen::Ref<const Vector>& q0,
                const Eigen::Ref<const Vector>& v0, const Matrix3& R0,
                const TaskReference& reference, const Eigen::Ref<const Vector>& a0_lb,
                const Eigen::Ref<const Vector>& a0_ub);

  /// The acceleration applied to the arm over the last period (a_{-1} of the
  /// acceleration-change penalty, rad/s^2, size nv); zero until set. Used by
  /// the next build().
  void set_previous_acceleration(const Eigen::Ref<const Vector>& a_prev) { a_prev_ = a_prev; }

  /// Predicted pose errors (6 per step, k = 1..N) of an input sequence a,
  /// against the level's pose targets: the reference, moved toward the free
  /// response where ControllerSettings::error_saturation clips the error.
  void pose_errors(const Eigen::Ref<const Vector>& a, Eigen::Ref<Vector> e) const;

  /// Priority rows: keep the high directions' pose errors of every step
  /// within those of `e_star` (inequality) or equal to them (equality).
  void set_priority(const Eigen::Ref<const Vector>& e_star, PriorityMode mode, double tol);

  /// Faster builds of H = G^T W G and g (same numbers up to rounding; both
  /// off = the reference: Eigen rank updates of every weighted row, for
  /// tests). `fixed` (default on): when N > 1 and every J_k (and every
  /// Jdot_k) is equal (fixed linearisation: high level, mpc) the prediction is
  /// Toeplitz in k - j and H, g come from a few nv x nv products. `varying`
  /// (default on): any other model with N > 1 (hmpc's refinement and low
  /// levels), the same rank updates by hmpc's own kernel (add_gram_lower in
  /// level_qp.cpp) instead of Eigen's.
  void set_structured_build(bool fixed, bool varying) {
    fast_path_ = fixed;
    structured_varying_ = varying;
  }
  /// Whether the last build() took the fixed-model path.
  bool last_build_was_fixed() const { return last_fixed_; }
  const QpProblem& problem() const { return qp_; }

  QpStatus solve() noexcept;
  const Vector& solution() const { return result_.x; }
  int iterations() const { return result_.iterations; }
  void reset() noexcept { solver_->reset(); }
  /// q, v at steps 0..N and a at 0..N-1 of an input sequence.
  void rollout(const Eigen::Ref<const Vector>& a, Matrix& q, Matrix& v, Matrix& acc) const;

 private:
  void build_prediction_matrices(const Eigen::Ref<const Vector>& v0);
  bool model_is_fixed() const;
  void build_fixed_prediction_matrices();
  void fill_fixed_G() const;  // G_ of the fixed model (Toeplitz)
  /// Targets, weights, residual of every step (yref_, w_, residual_).
  void build_targets(double t, const TaskReference& reference, const Matrix3& R0);
  /// w_ of step k (1..N) from the phase's priorities and this level's role.
  void set_step_weights(int k, const Priorities& pr);
  /// H, g from the targets (after build_targets).
  void build_cost();
  void build_fixed_gauss_newton();
  // ControllerSettings::error_saturation on step k's pose targets (yref_).
  void saturate_pose_error(int k, const DirectionMask& high, const DirectionMask& low, double wp,
                           double wo);
  // G^T W G (lower triangle, Hs_) and G^T W r (qp_.g) over the rows with
  // w[r] > 0, for any model: by the structured or the general build.
  void gauss_newton_varying(const Vector& w);
  void gauss_newton_rows(const Vector& w);  // own kernel: add_gram_lower per step
  // Reference: rank updates of the rows with w[r] > 0 (any model), into Hs_
  // (lower triangle) and qp_.g.
  void gauss_newton_general(const Vector& w);
  // sqrt(w)-scaled rows of step k (1..N) with w > 0 into `out`'s first rows
  // (columns 0..k nv), their residuals into rs_; returns how many.
  template <class Rows>
  int gather_weighted_rows(const Vector& w, int k, Rows& out);
  void build_joint_constraints(const Eigen::Ref<const Vector>& q0,
                               const Eigen::Ref<const Vector>& v0,
                               const Eigen::Ref<const Vector>& a0_lb,
                               const Eigen::Ref<const Vector>& a0_ub);

  const JointLimits limits_;
  const ControllerSettings settings_;
  const int N_, nv_, n_, m_joint_, m_;
  const LevelRole role_;
  const bool priority_rows_;
  bool fast_path_ = true, structured_varying_ = true, last_fixed_ = false;

  std::vector<Matrix6x> J_, Jd_;    // model, k = 0..N-1
  std::vector<Matrix6x> JC_, JdC_;  // cumulative sums, k = 0..N
  // 12N x n: [pose_k; vel_k] rows per step. Mutable: the fixed-model path
  // writes it only when the priority rows or pose_errors() need it.
  mutable RowMatrix G_;
  mutable bool g_stale_ = false;
  Vector y0_;                                   // 12N: free response
  Vector yref_;                                 // 12N: targets
  Vector w_;                                    // 12N: row weights (0 = not in cost)
  std::vector<std::array<bool, 6>> high_mask_;  // per step: directions of priority
  std::vector<int> phase_;                      // per step: task phase of its sample
  Vector ra_, rv_, rj_;                         // per-joint regularisation weights
  Vector a_prev_;                               // nv: last applied acceleration
  Matrix Sq_, Sv_;                              // constant: n x n joint position / velocity maps
  RowMatrix H_reg_;                             // constant: n x n regularisation Hessian
  Matrix Hs_;                                   // scratch n x n: G^T W G, lower triangle
  Matrix Gs_;                                   // scratch 12 x n: sqrt(W) rows of one step
  RowMatrix Gr_;                                // the same, row-major (own kernel)
  Vector rs_;                                   // scratch 12: sqrt(W) residual of one step
  Matrix Mp_, Ma_, Mb_, Mc_;                    // scratch nv x nv: J'WpJ, J'WvJ, J'WvJd, Jd'WvJd
  Matrix6x WJ_;                                 // scratch 6 x nv
  Vector residual_;                             // scratch 12N
  Vector w_add_;                                // scratch 12N: build_on's added row weights
  Vector q_free_, v_free_;                      // n
  Vector qb_, vb_;                              // braking rollout scratch (nv)

  QpProblem qp_;
  std::unique_ptr<QpSolver> solver_;
  QpResult result_;
};

}  // namespace hmpc::detail
