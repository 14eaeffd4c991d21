#include "level_qp.hpp"

#include <cassert>
#include <cmath>
#include <limits>

#include "hmpc/robot/kinematics.hpp"

namespace hmpc::detail {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

/// H(c1, c2) += sum_r G(r, c1) G(r, c2) for c2 <= c1 < cols: the lower
/// triangle of the leading cols x cols block of the column-major H (leading
/// dimension ldh), G row-major (rows x cols, leading dimension ldg). Four
/// rows per pass, so each column of H is loaded and stored once per four
/// rows, its inner loop contiguous in both. At hmpc's sizes (6 or 12 rows,
/// up to 60 columns) Eigen's rankUpdate spends more in packing and blocking
/// than in arithmetic (docs/performance.md).
void add_gram_lower(double* H, int ldh, const double* G, int ldg, int rows, int cols) noexcept {
  int r = 0;
  for (; r + 4 <= rows; r += 4) {
    const double* __restrict g0 = G + static_cast<std::ptrdiff_t>(r) * ldg;
    const double* __restrict g1 = g0 + ldg;
    const double* __restrict g2 = g1 + ldg;
    const double* __restrict g3 = g2 + ldg;
    for (int c2 = 0; c2 < cols; ++c2) {
      const double s0 = g0[c2], s1 = g1[c2], s2 = g2[c2], s3 = g3[c2];
      double* __restrict h = H + static_cast<std::ptrdiff_t>(c2) * ldh;
      for (int c1 = c2; c1 < cols; ++c1)
        h[c1] += (s0 * g0[c1] + s1 * g1[c1]) + (s2 * g2[c1] + s3 * g3[c1]);
    }
  }
  for (; r + 2 <= rows; r += 2) {
    const double* __restrict g0 = G + static_cast<std::ptrdiff_t>(r) * ldg;
    const double* __restrict g1 = g0 + ldg;
    for (int c2 = 0; c2 < cols; ++c2) {
      const double s0 = g0[c2], s1 = g1[c2];
      double* __restrict h = H + static_cast<std::ptrdiff_t>(c2) * ldh;
      for (int c1 = c2; c1 < cols; ++c1) h[c1] += s0 * g0[c1] + s1 * g1[c1];
    }
  }
  for (; r < rows; ++r) {
    const double* __restrict g0 = G + static_cast<std::ptrdiff_t>(r) * ldg;
    for (int c2 = 0; c2 < cols; ++c2) {
      const double s0 = g0[c2];
      double* __restrict h = H + static_cast<std::ptrdiff_t>(c2) * ldh;
      for (int c1 = c2; c1 < cols; ++c1) h[c1] += s0 * g0[c1];
    }
  }
}
}  // namespace

LevelQp::LevelQp(const RobotModel& model, const ControllerSettings& settings, int N, LevelRole role,
                 bool priority_rows, const QpSolverFactory& make_solver)
    : limits_(model.limits()),
      settings_(settings),
      N_(N),
      nv_(model.nv()),
      n_(N * model.nv()),
      m_joint_(2 * N * model.nv()),
      m_(2 * N * model.nv() + (priority_rows ? 6 * N : 0)),
      role_(role),
      priority_rows_(priority_rows) {
  assert(N >= 1);
  J_.assign(N_, Matrix6x::Zero(6, nv_));
  Jd_.assign(N_, Matrix6x::Zero(6, nv_));
  JC_.assign(N_ + 1, Matrix6x::Zero(6, nv_));
  JdC_.assign(N_ + 1, Matrix6x::Zero(6, nv_));
  G_ = RowMatrix::Zero(12 * N_, n_);
  y0_ = Vector::Zero(12 * N_);
  yref_ = Vector::Zero(12 * N_);
  w_ = Vector::Zero(12 * N_);
  residual_ = Vector::Zero(12 * N_);
  w_add_ = Vector::Zero(12 * N_);
  high_mask_.assign(N_, std::array<bool, 6>{});
  phase_.assign(N_, 0);
  q_free_ = Vector::Zero(n_);
  v_free_ = Vector::Zero(n_);
  qb_ = Vector::Zero(nv_);
  vb_ = Vector::Zero(nv_);

  // Regularisation relative to each joint's own capability (paper's R term):
  // an acceleration of regularisation_accel_fraction * a_max costs as much as
  // a position error of position_tolerance.
  // The acceleration-change weight: a change of a_max * dt / tau in one
  // period (a jerk of a_max / tau, i.e. a_max reached from zero in tau
  // seconds) costs as much as a position error of position_tolerance in one
  // step; tau = regularisation_jerk_time, 0 = no penalty. Per step, so the
  // same physical jerk costs the same at every dt.
  ra_.resize(nv_);
  rv_.resize(nv_);
  rj_.resize(nv_);
  a_prev_ = Vector::Zero(nv_);
  // Only on levels that plan a trajectory (N > 1): with N = 1 the term
  // only ties a_0 to the last command, a first-order filter in the loop
  // whose lag destabilised hqp on the spiral (docs/formulation.md).
  const double tau = N_ > 1 ? settings_.regularisation_jerk_time : 0.0;
  for (int j = 0; j < nv_; ++j) {
    const double sa = settings_.regularisation_accel_fraction * limits_.a_max[j];
    const double sv = settings_.regularisation_velocity_fraction * limits_.v_max[j];
    const double sj = limits_.a_max[j] * settings_.dt;
    ra_[j] = 1.0 / (sa * sa);
    rv_[j] = 1.0 / (sv * sv);
    rj_[j] = tau * tau / (sj * sj);
  }

  // Constant joint maps of the double integrator, rows k = 1..N:
  //   q_k = q_0 + k dt v_0 + dt^2 sum_{j<k} (k - j - 1/2) a_j
  //   v_k = v_0 + dt sum_{j<k} a_j
  const double dt = settings_.dt;
  Sq_ = Matrix::Zero(n_, n_);
  Sv_ = Matrix::Zero(n_, n_);
  for (int k = 1; k <= N_; ++k)
    for (int j = 0; j < k; ++j) {
      const auto I = Matrix::Identity(nv_, nv_);
      Sq_.block((k - 1) * nv_, j * nv_, nv_, nv_) = dt * dt * (k - j - 0.5) * I;
      Sv_.block((k - 1) * nv_, j * nv_, nv_, nv_) = dt * I;
    }

  // Constant regularisation Hessian R_a + Sv^T R_v Sv. Sv is dt times a
  // block lower-triangular of identities, so Sv^T R_v Sv has blocks
  // dt^2 (N - max(i,j)) R_v.
  H_reg_ = RowMatrix::Zero(n_, n_);  // the storage order of qp_.H: a contiguous +=
  for (int k = 0; k < N_; ++k)
    for (int j = 0; j < nv_; ++j) H_reg_(k * nv_ + j, k * nv_ + j) += ra_[j];
  for (int bi = 0; bi < N_; ++bi)
    for (int bj = 0; bj < N_; ++bj) {
      const double c = dt * dt * (N_ - std::max(bi, bj));
      for (int j = 0; j < nv_; ++j) H_reg_(bi * nv_ + j, bj * nv_ + j) += c * rv_[j];
    }
  // Acceleration change sum_{k=0..N-1} |a_k - a_{k-1}|^2_{R_j} (a_{-1} given
  // in build): block-tridiagonal, diagonal 2 R_j except R_j on the last
  // block (a_{N-1} enters one difference only), off-diagonal -R_j. The
  // a_{-1} part is the gradient -R_j a_{-1} on block 0.
  for (int k = 0; k < N_; ++k)
    for (int j = 0; j < nv_; ++j) {
      const int r = k * nv_ + j;
      H_reg_(r, r) += (k + 1 < N_ ? 2.0 : 1.0) * rj_[j];
      if (k + 1 < N_) {
        H_reg_(r, r + nv_) -= rj_[j];
        H_reg_(r + nv_, r) -= rj_[j];
      }
    }
  Hs_ = Matrix::Zero(n_, n_);
  Mp_ = Matrix::Zero(nv_, nv_);
  Ma_ = Matrix::Zero(nv_, nv_);
  Mb_ = Matrix::Zero(nv_, nv_);
  Mc_ = Matrix::Zero(nv_, nv_);
  WJ_ = Matrix6x::Zero(6, nv_);
  Gs_ = Matrix::Zero(12, n_);
  Gr_ = RowMatrix::Zero(12, n_);
  rs_ = Vector::Zero(12);

  qp_ = QpProblem(n_, m_);
  qp_.A.topRows(n_) = Sq_;
  qp_.A.middleRows(n_, n_) = Sv_;
  // The joint rows are never written again: tell the solver (the priority
  // rows below them change every step).
  qp_.unchanged_rows = m_joint_;
  QpSettings qs;
  qs.max_iterations = settings_.qp_max_iterations;
  qs.hot_start = settings_.qp_hot_start;
  solver_ = make_solver();
  solver_->setup(n_, m_, qs);
  result_ = solver_->make_result();
}

void LevelQp::build(double t, const Eigen::Ref<const Vector>& q0,
                    const Eigen::Ref<const Vector>& v0, const Vector3& p0, const Matrix3& R0,
                    const TaskReference& reference, const Eigen::Ref<const Vector>& a0_lb,
                    const Eigen::Ref<const Vector>& a0_ub) {
  // N = 1 (hqp) is one rank update either way: the general path, bit for
  // bit the same numbers as before the fast path existed.
  last_fixed_ = fast_path_ && N_ > 1 && model_is_fixed();
  if (last_fixed_)
    build_fixed_prediction_matrices();
  else
    build_prediction_matrices(v0);
  y0_.setZero();
  const double dt = settings_.dt;
  for (int k = 1; k <= N_; ++k) {
    auto pose = y0_.segment<6>(12 * (k - 1));
    auto vel = y0_.segment<6>(12 * (k - 1) + 6);
    pose.noalias() = dt * JC_[k] * v0;
    pose.head<3>() += p0;
    vel.noalias() = J_[0] * v0;
    vel.noalias() += dt * JdC_[k] * v0;
  }
  build_joint_constraints(q0, v0, a0_lb, a0_ub);  // also fills q_free_, v_free_
  build_targets(t, reference, R0);
  build_cost();
}

void LevelQp::build_on(const LevelQp& base, double t, const Eigen::Ref<const Vector>& q0,
                       const Eigen::Ref<const Vector>& v0, const Matrix3& R0,
                       const TaskReference& reference, const Eigen::Ref<const Vector>& a0_lb,
                       const Eigen::Ref<const Vector>& a0_ub) {
  assert(base.N_ == N_ && base.nv_ == nv_);
  // Same model sequence: the prediction and the free response are base's
  // (copies into storage of the same size: no allocation).
  last_fixed_ = base.last_fixed_;
  for (int k = 0; k <= N_; ++k) {
    JC_[k] = base.JC_[k];
    JdC_[k] = base.JdC_[k];
  }
  if (base.g_stale_) base.fill_fixed_G();
  G_ = base.G_;
  g_stale_ = false;
  y0_ = base.y0_;
  build_joint_constraints(q0, v0, a0_lb, a0_ub);
  if (role_ != LevelRole::Weighted && base.role_ != LevelRole::Weighted) {
    // Same samples, same free response, same direction masks: the saturated
    // targets are base's (saturate_pose_error does not depend on the role
    // outside mpc), only the weights are this level's.
    yref_ = base.yref_;
    residual_ = base.residual_;
    high_mask_ = base.high_mask_;
    phase_ = base.phase_;
    for (int k = 1; k <= N_; ++k)
      set_step_weights(k, reference.spec().phases[phase_[k - 1]].priorities);
  } else {
    build_targets(t, reference, R0);
  }
  // Rows of base must be rows of this level with the same weight and
  // residual; the added ones are this level's others.
  bool nested = !last_fixed_;
  for (int r = 0; r < 12 * N_ && nested; ++r) {
    if (base.w_[r] > 0.0) {
      nested = w_[r] == base.w_[r] && residual_[r] == base.residual_[r];
      w_add_[r] = 0.0;
    } else {
      w_add_[r] = w_[r];
    }
  }
  if (!nested) {
    build_cost();
    return;
  }
  gauss_newton_varying(w_add_);
  qp_.H = Hs_.selfadjointView<Eigen::Lower>();
  qp_.H += base.qp_.H;  // base's G^T W G plus the (shared) regularisation
  qp_.g += base.qp_.g;
}

void LevelQp::build_prediction_matrices(const Eigen::Ref<const Vector>& /*v0*/) {
  const double dt = settings_.dt, dt2 = dt * dt;
  g_stale_ = false;
  JC_[0].setZero();
  JdC_[0].setZero();
  for (int k = 0; k < N_; ++k) {
    JC_[k + 1] = JC_[k] + J_[k];
    JdC_[k + 1] = JdC_[k] + Jd_[k];
  }
  // Block (k, j), j < k, of the pose and velocity rows (docs/formulation.md):
  //   pose: dt^2 (JC_k - JC_{j+1}) + dt^2/2 J_j
  //   vel:  dt J_j + dt^2 (JdC_k - JdC_{j+1})
  for (int k = 1; k <= N_; ++k)
    for (int j = 0; j < k; ++j) {
      auto pose = G_.block(12 * (k - 1), j * nv_, 6, nv_);
      auto vel = G_.block(12 * (k - 1) + 6, j * nv_, 6, nv_);
      pose = dt2 * (JC_[k] - JC_[j + 1]) + (0.5 * dt2) * J_[j];
      vel = dt * J_[j] + dt2 * (JdC_[k] - JdC_[j + 1]);
    }
}

bool LevelQp::model_is_fixed() const {
  for (int k = 1; k < N_; ++k)
    if (!(J_[k].array() == J_[0].array()).all() || !(Jd_[k].array() == Jd_[0].array()).all())
      return false;
  return true;
}

void LevelQp::build_fixed_prediction_matrices() {
  // J_k = J, Jdot_k = Jdot: JC_k = k J, and block (k, j) depends on m = k - j
  // only (Toeplitz): pose dt^2 (m - 1/2) J, vel dt J + dt^2 (m - 1) Jdot.
  const Matrix6x& J = J_[0];
  const Matrix6x& Jd = Jd_[0];
  for (int k = 0; k <= N_; ++k) {
    JC_[k] = double(k) * J;
    JdC_[k] = double(k) * Jd;
  }
  // The fixed-model cost is built from J, Jdot directly: G itself is needed
  // only by the priority rows and pose_errors(), so it is written when one
  // of them asks (the high level and mpc never do).
  g_stale_ = true;
  if (priority_rows_) fill_fixed_G();
}

void LevelQp::fill_fixed_G() const {
  const double dt = settings_.dt, dt2 = dt * dt;
  const Matrix6x& J = J_[0];
  const Matrix6x& Jd = Jd_[0];
  for (int k = 1; k <= N_; ++k)
    for (int j = 0; j < k; ++j) {
      const double m = k - j;
      G_.block(12 * (k - 1), j * nv_, 6, nv_) = (dt2 * (m - 0.5)) * J;
      G_.block(12 * (k - 1) + 6, j * nv_, 6, nv_) = dt * J + (dt2 * (m - 1.0)) * Jd;
    }
  g_stale_ = false;
}

void LevelQp::build_fixed_gauss_newton() {
  // With G_ki = [alpha_{k-i} J; dt J + beta_{k-i} Jd] (alpha_m = dt^2 (m - 1/2),
  // beta_m = dt^2 (m - 1)) and W_k = diag(Wp_k, Wv_k):
  //   H_ij = sum_{k > max(i,j)} alpha_{k-i} alpha_{k-j} J'Wp_k J + dt^2 J'Wv_k J
  //          + dt beta_{k-j} J'Wv_k Jd + dt beta_{k-i} Jd'Wv_k J + beta_{k-i} beta_{k-j} Jd'Wv_k Jd
  // Steps with the same weights (runs of equal W_k: one run, or a few at a
  // phase switch or a terminal weight) share the four nv x nv products, so a
  // run costs 4 small products plus scalar sums instead of rank updates of
  // all its rows (docs/formulation.md, section 3).
  const double dt = settings_.dt, dt2 = dt * dt;
  const Matrix6x& J = J_[0];
  const Matrix6x& Jd = Jd_[0];
  auto alpha = [dt2](int m) { return dt2 * (m - 0.5); };
  auto beta = [dt2](int m) { return dt2 * (m - 1.0); };
  Hs_.setZero();  // lower block triangle
  int k0 = 1;
  while (k0 <= N_) {
    int k1 = k0;  // run [k0, k1] of steps with equal weights
    while (k1 < N_ && w_.segment<12>(12 * k1) == w_.segment<12>(12 * (k1 - 1))) ++k1;
    const auto wp = w_.segment<6>(12 * (k0 - 1));
    const auto wv = w_.segment<6>(12 * (k0 - 1) + 6);
    const bool has_p = (wp.array() > 0.0).any(), has_v = (wv.array() > 0.0).any();
    if (has_p) {
      WJ_.noalias() = wp.asDiagonal() * J;
      Mp_.noalias() = J.transpose() * WJ_;
    }
    if (has_v) {
      WJ_.noalias() = wv.asDiagonal() * J;
      Ma_.noalias() = J.transpose() * WJ_;
      Mb_.noalias() = WJ_.transpose() * Jd;  // J' Wv Jd
      WJ_.noalias() = wv.asDiagonal() * Jd;
      Mc_.noalias() = Jd.transpose() * WJ_;
    }
    if (has_p || has_v)
      for (int i = 0; i < N_; ++i)
        for (int j = 0; j <= i; ++j) {
          // Steps k of the run with k > i (>= j).
          const int ka = std::max(k0, i + 1);
          if (ka > k1) continue;
          double cp = 0, ca = 0, cbj = 0, cbi = 0, cc = 0;
          for (int k = ka; k <= k1; ++k) {
            cp += alpha(k - i) * alpha(k - j);
            ca += dt2;
            cbj += dt * beta(k - j);
            cbi += dt * beta(k - i);
            cc += beta(k - i) * beta(k - j);
          }
          auto blk = Hs_.block(i * nv_, j * nv_, nv_, nv_);
          if (has_p) blk += cp * Mp_;
          if (has_v) blk += ca * Ma_ + cbj * Mb_ + cbi * Mb_.transpose() + cc * Mc_;
        }
    k0 = k1 + 1;
  }
  // Mirror the lower triangle: H exactly symmetric, as the general path's.
  qp_.H = Hs_.selfadjointView<Eigen::Lower>();
  // g_j = J' sum_{k>j} (alpha_{k-j} Wp_k r_p,k + dt Wv_k r_v,k) + Jd' sum_{k>j} beta_{k-j} Wv_k
  // r_v,k
  for (int j = 0; j < N_; ++j) {
    Vector6 u = Vector6::Zero(), s = Vector6::Zero();
    for (int k = j + 1; k <= N_; ++k) {
      const auto r = residual_.segment<12>(12 * (k - 1));
      const auto w = w_.segment<12>(12 * (k - 1));
      const Vector6 zv = w.tail<6>().cwiseProduct(r.tail<6>());
      u += alpha(k - j) * w.head<6>().cwiseProduct(r.head<6>()) + dt * zv;
      s += beta(k - j) * zv;
    }
    qp_.g.segment(j * nv_, nv_).noalias() = J.transpose() * u;
    qp_.g.segment(j * nv_, nv_).noalias() += Jd.transpose() * s;
  }
}

void LevelQp::build_targets(double t, const TaskReference& reference, const Matrix3& R0) {
  const double dt = settings_.dt;
  const double wp = 1.0 / (settings_.position_tolerance * settings_.position_tolerance);
  const double wo = 1.0 / (settings_.orientation_tolerance * settings_.orientation_tolerance);
  TaskSample s;
  for (int k = 1; k <= N_; ++k) {
    reference.sample(t + k * dt, s);
    const auto& pr = reference.spec().phases[s.phase].priorities;
    auto ref = yref_.segment<12>(12 * (k - 1));
    ref.segment<3>(0) = s.p;
    ref.segment<3>(3) = log3(s.R * R0.transpose());
    ref.segment<3>(6) = s.v;
    ref.segment<3>(9) = s.w;
    phase_[k - 1] = s.phase;
    set_step_weights(k, pr);
    if (settings_.error_saturation > 0.0) saturate_pose_error(k, pr.high, pr.low, wp, wo);
  }
  residual_ = y0_ - yref_;
}

void LevelQp::set_step_weights(int k, const Priorities& pr) {
  const double dt = settings_.dt;
  const double wp = 1.0 / (settings_.position_tolerance * settings_.position_tolerance);
  const double wo = 1.0 / (settings_.orientation_tolerance * settings_.orientation_tolerance);
  const double wv = settings_.velocity_weight * dt * dt;
  const double terminal = (k == N_) ? settings_.terminal_weight : 1.0;
  for (int i = 0; i < 6; ++i) {
    double level_weight = 0.0;
    switch (role_) {
      case LevelRole::High:
        level_weight = pr.high[i] ? 1.0 : 0.0;
        break;
      case LevelRole::Low:
        level_weight =
            pr.low[i] ? 1.0 : ((pr.high[i] && settings_.low_level_keeps_high_cost) ? 1.0 : 0.0);
        break;
      case LevelRole::Weighted:
        level_weight = pr.high[i] ? 1.0 : (pr.low[i] ? settings_.mpc_secondary_ratio : 0.0);
        break;
    }
    high_mask_[k - 1][i] = pr.high[i];
    const double wdir = (i < 3 ? wp : wo) * level_weight;
    w_[12 * (k - 1) + i] = wdir * terminal;
    w_[12 * (k - 1) + 6 + i] = wdir * wv;
  }
}

void LevelQp::build_cost() {
  const double dt = settings_.dt;
  // H = G^T W G + R_a + Sv^T R_v Sv + D^T R_j D,
  // g = G^T W (y0 - yref) + Sv^T R_v v_free - [R_j a_{-1}; 0].
  // G^T W G is summed over the weighted rows only (a level weights 6 to 12
  // of each step's 12 rows), each row restricted to the columns it can touch:
  // step k depends on a_0..a_{k-1} only (G is block lower-triangular), so its
  // rows are a symmetric rank update of the leading k nv x k nv block. About
  // 1/6 of the flops of the dense 12N x n product at N = 10 (docs/performance.md).
  if (last_fixed_) {
    build_fixed_gauss_newton();
  } else {
    gauss_newton_varying(w_);
    qp_.H = Hs_.selfadjointView<Eigen::Lower>();
  }
  // The regularisation part of H is constant (constructor).
  qp_.H += H_reg_;
  // Sv^T R_v v_free with v_free = v0 at every step: block j gets dt (N - j) R_v v0.
  for (int bj = 0; bj < N_; ++bj)
    for (int j = 0; j < nv_; ++j) qp_.g[bj * nv_ + j] += dt * (N_ - bj) * rv_[j] * v_free_[j];
  qp_.g.head(nv_) -= rj_.cwiseProduct(a_prev_);
}

void LevelQp::saturate_pose_error(int k, const DirectionMask& high, const DirectionMask& low,
                                  double wp, double wo) {
  // The weights of the saturation are those of the task, not of this
  // level's cost: every level of a hierarchy (high, refinement, low) then
  // moves the same target, so the priority rows' e* (measured in the low
  // level against its target) and the low level's errors agree. Only the
  // weighted mpc ranks the secondary directions lower, as its cost does.
  auto pose0 = y0_.segment<6>(12 * (k - 1));
  auto ref = yref_.segment<6>(12 * (k - 1));
  const double c = settings_.error_saturation;
  for (int b = 0; b < 2; ++b) {  // position rows, orientation rows
    const double wb = b == 0 ? wp : wo;
    double norm2 = 0.0;
    for (int i = 3 * b; i < 3 * b + 3; ++i) {
      const double d = role_ == LevelRole::Weighted
                           ? (high[i] ? 1.0 : (low[i] ? settings_.mpc_secondary_ratio : 0.0))
                           : ((high[i] || low[i]) ? 1.0 : 0.0);
      const double e = pose0[i] - ref[i];
      norm2 += wb * d * e * e;
    }
    if (!(norm2 > c * c)) continue;
    // Target moved toward the free response: error direction kept, its
    // weighted size c. Rows of other directions scale alike (consistent).
    const double scale = c / std::sqrt(norm2);
    for (int i = 3 * b; i < 3 * b + 3; ++i) ref[i] = pose0[i] - scale * (pose0[i] - ref[i]);
  }
}

void LevelQp::gauss_newton_varying(const Vector& w) {
  // N = 1 (hqp): the general path, bit for bit the numbers from before the
  // kernel existed.
  if (structured_varying_ && N_ > 1)
    gauss_newton_rows(w);
  else
    gauss_newton_general(w);
}

template <class Rows>
int LevelQp::gather_weighted_rows(const Vector& w, int k, Rows& out) {
  const int cols = k * nv_;
  int rows = 0;
  for (int i = 0; i < 12; ++i) {
    const int r = 12 * (k - 1) + i;
    if (!(w[r] > 0.0)) continue;
    const double sw = std::sqrt(w[r]);
    out.row(rows).head(cols) = sw * G_.row(r).head(cols);
    rs_[rows] = sw * residual_[r];
    ++rows;
  }
  return rows;
}

void LevelQp::gauss_newton_rows(const Vector& w) {
  Hs_.setZero();
  qp_.g.setZero();
  for (int k = 1; k <= N_; ++k) {
    const int cols = k * nv_;
    const int rows = gather_weighted_rows(w, k, Gr_);
    if (rows == 0) continue;
    add_gram_lower(Hs_.data(), n_, Gr_.data(), n_, rows, cols);
    for (int e = 0; e < rows; ++e) qp_.g.head(cols) += rs_[e] * Gr_.row(e).head(cols).transpose();
  }
}

void LevelQp::gauss_newton_general(const Vector& w) {
  Hs_.setZero();
  qp_.g.setZero();
  for (int k = 1; k <= N_; ++k) {
    const int cols = k * nv_;
    const int rows = gather_weighted_rows(w, k, Gs_);
    if (rows == 0) continue;
    const auto Gk = Gs_.topLeftCorner(rows, cols);
    Hs_.topLeftCorner(cols, cols).selfadjointView<Eigen::Lower>().rankUpdate(Gk.transpose());
    qp_.g.head(cols).noalias() += Gk.transpose() * rs_.head(rows);
  }
}

void LevelQp::build_joint_constraints(const Eigen::Ref<const Vector>& q0,
                                      const Eigen::Ref<const Vector>& v0,
                                      const Eigen::Ref<const Vector>& a0_lb,
                                      const Eigen::Ref<const Vector>& a0_ub) {
  const double dt = settings_.dt;
  // Box: |a_k| <= A, and the first input inside the viable bounds.
  for (int k = 0; k < N_; ++k) {
    qp_.lb.segment(k * nv_, nv_) = -limits_.a_max;
    qp_.ub.segment(k * nv_, nv_) = limits_.a_max;
  }
  qp_.lb.head(nv_) = a0_lb;
  qp_.ub.head(nv_) = a0_ub;
  // Rows q_k, v_k (k = 1..N) within the limits, widened where needed to
  // contain the braking rollout: braking is then always feasible, so the QP
  // is feasible from every state (also one outside the limits).
  qb_ = q0;
  vb_ = v0;
  for (int k = 1; k <= N_; ++k) {
    for (int j = 0; j < nv_; ++j) {
      const double a = std::clamp(-vb_[j] / dt, k == 1 ? a0_lb[j] : -limits_.a_max[j],
                                  k == 1 ? a0_ub[j] : limits_.a_max[j]);
      qb_[j] += vb_[j] * dt + 0.5 * a * dt * dt;
      vb_[j] += a * dt;
      const int r = (k - 1) * nv_ + j;
      const double qfree = q0[j] + k * dt * v0[j];
      q_free_[r] = qfree;
      v_free_[r] = v0[j];
      qp_.lbA[r] = std::min(limits_.q_min[j], qb_[j]) - qfree;
      qp_.ubA[r] = std::max(limits_.q_max[j], qb_[j]) - qfree;
      qp_.lbA[n_ + r] = std::min(-limits_.v_max[j], vb_[j]) - v0[j];
      qp_.ubA[n_ + r] = std::max(limits_.v_max[j], vb_[j]) - v0[j];
    }
  }
  if (priority_rows_) {
    for (int k = 0; k < N_; ++k)
      qp_.A.block(m_joint_ + 6 * k, 0, 6, n_) = G_.block(12 * k, 0, 6, n_);
    qp_.lbA.tail(6 * N_).setConstant(-kInf);
    qp_.ubA.tail(6 * N_).setConstant(kInf);
  }
}

void LevelQp::pose_errors(const Eigen::Ref<const Vector>& a, Eigen::Ref<Vector> e) const {
  assert(a.size() == n_ && e.size() == 6 * N_);
  if (g_stale_) fill_fixed_G();
  for (int k = 0; k < N_; ++k) {
    e.segment<6>(6 * k).noalias() = G_.block(12 * k, 0, 6, n_) * a;
    e.segment<6>(6 * k) += y0_.segment<6>(12 * k) - yref_.segment<6>(12 * k);
  }
}

void LevelQp::set_priority(const Eigen::Ref<const Vector>& e_star, PriorityMode mode, double tol) {
  assert(priority_rows_ && e_star.size() == 6 * N_);
  const double row_scale = settings_.dt * settings_.dt;
  for (int k = 0; k < N_; ++k)
    for (int i = 0; i < 6; ++i) {
      const int r = m_joint_ + 6 * k + i;
      if (!high_mask_[k][i]) {
        // Unbounded row: it can never bind, and zeroed it costs the
        // (sparse) constraint products nothing.
        qp_.A.row(r).setZero();
        qp_.lbA[r] = -kInf;
        qp_.ubA[r] = kInf;
        continue;
      }
      // Row value is G_r a; the error is G_r a + c_r with c = y0 - yref.
      const double c = y0_[12 * k + i] - yref_[12 * k + i];
      const double es = e_star[6 * k + i];
      if (mode == PriorityMode::Inequality) {
        qp_.lbA[r] = -std::abs(es) - tol - c;
        qp_.ubA[r] = std::abs(es) + tol - c;
      } else {
        qp_.lbA[r] = es - tol - c;
        qp_.ubA[r] = es + tol - c;
      }
      // Every priority row rescaled to norm dt^2 (that of dt^2 J with a unit
      // Jacobian row): the same constraint, but a row near a singularity,
      // whose norm falls far below that, no longer sits in qpOASES's working
      // set next to well-scaled ones (it stopped with numerical errors there:
      // hmpc's fallbacks on the out-of-reach and singular paths of
      // test_fallbacks). Unit norm instead made the shared KKT check's
      // absolute tolerance reject an answer (hqp, D, first step).
      const double nrm = qp_.A.row(r).norm() / row_scale;
      if (nrm > 0.0) {
        qp_.A.row(r) /= nrm;
        qp_.lbA[r] /= nrm;
        qp_.ubA[r] /= nrm;
      }
    }
}

QpStatus LevelQp::solve() noexcept { return solver_->solve(qp_, result_); }

void LevelQp::rollout(const Eigen::Ref<const Vector>& a, Matrix& q, Matrix& v, Matrix& acc) const {
  // q(:,0), v(:,0) hold the initial state on entry.
  const double dt = settings_.dt;
  for (int k = 0; k < N_; ++k) {
    acc.col(k) = a.segment(k * nv_, nv_);
    q.col(k + 1) = q.col(k) + dt * v.col(k) + (0.5 * dt * dt) * acc.col(k);
    v.col(k + 1) = v.col(k) + dt * acc.col(k);
  }
}

}  // namespace hmpc::detail
