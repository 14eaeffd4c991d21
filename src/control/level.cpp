#include "level.hpp"

#include <algorithm>
#include <cassert>
#include <limits>

#include "constraints.hpp"
#include "cost.hpp"
#include "hmpc/control/safety.hpp"

namespace hmpc::detail {

LevelModel::LevelModel(const RobotModel& robot, const ControllerSettings& s, int N_,
                       LevelRole role_, bool priority)
    : limits(controller_limits(robot.limits(), s)),
      dt(s.dt),
      task(s.task),
      regularisation(s.regularisation),
      limit_margin(s.limit_margin),
      hierarchy(s.hierarchy),
      noise_q(s.arm.position_noise),
      noise_v(s.arm.velocity_noise),
      noise_sigmas(s.arm.margin_sigmas),
      planner_dt(s.planner.dt),
      N(N_),
      nv(robot.nv()),
      n(N_ * robot.nv()),
      m_joint(2 * N_ * robot.nv()),
      m(2 * N_ * robot.nv() + (priority ? 6 * N_ : 0)),
      role(role_),
      priority_rows(priority) {
  assert(N >= 1);
  // Regularisation relative to each joint's own capability (paper's R
  // term): an acceleration of regularisation_accel_fraction * a_max, or a
  // velocity of regularisation_velocity_fraction * v_max, costs as much as a
  // position error of position_tolerance. The acceleration change: a change
  // of a_max dt / tau in one period (a_max reached from zero in tau seconds)
  // costs as much, per step, so the same physical jerk costs the same at
  // every dt; tau = regularisation_jerk_time, 0 = none. Only on levels that
  // plan a trajectory (N > 1): with N = 1 the term only ties a_0 to the last
  // command, a first-order filter in the loop whose lag destabilises hqp
  // (docs/formulation.md).
  ra.resize(nv);
  rv.resize(nv);
  rj.resize(nv);
  const double tau = N > 1 ? regularisation.jerk_time : 0.0;
  for (int j = 0; j < nv; ++j) {
    const double sa = regularisation.accel_fraction * limits.a_max[j];
    const double sv = regularisation.velocity_fraction * limits.v_max[j];
    const double sj = limits.a_max[j] * dt;
    ra[j] = 1.0 / (sa * sa);
    rv[j] = 1.0 / (sv * sv);
    rj[j] = tau * tau / (sj * sj);
  }

  // The limit margin ranks with the secondary directions: their weight
  // (times mpc_secondary_ratio on the weighted level), none on High levels.
  const double wtol = 1.0 / (limit_margin.tolerance * limit_margin.tolerance);
  const double margin_weight = role == LevelRole::Low        ? wtol
                               : role == LevelRole::Weighted ? wtol * task.mpc_secondary_ratio
                                                             : 0.0;
  wm = limit_margin.fraction > 0 ? margin_weight : 0.0;
  lookahead = limit_margin.lookahead * limits.v_max.cwiseQuotient(limits.a_max);
  limit_margin_band(limits, limit_margin.fraction, band_lo, band_hi);
  band_ramp = (0.5 * limit_margin.fraction * (limits.q_max - limits.q_min))
                  .cwiseMax(std::numeric_limits<double>::min());

  // Joint maps of the double integrator, rows k = 1..N:
  //   q_k = q_0 + k dt v_0 + dt^2 sum_{j<k} (k - j - 1/2) a_j
  //   v_k = v_0 + dt sum_{j<k} a_j

  Sq = Matrix::Zero(n, n);
  Sv = Matrix::Zero(n, n);
  for (int k = 1; k <= N; ++k)
    for (int j = 0; j < k; ++j) {
      const auto I = Matrix::Identity(nv, nv);
      Sq.block((k - 1) * nv, j * nv, nv, nv) = dt * dt * (k - j - 0.5) * I;
      Sv.block((k - 1) * nv, j * nv, nv, nv) = dt * I;
    }

  // R_a + Sv' R_v Sv: Sv is dt times a block lower triangle of identities,
  // so Sv' R_v Sv has blocks dt^2 (N - max(i, j)) R_v.
  H_reg = RowMatrix::Zero(n, n);
  for (int k = 0; k < N; ++k)
    for (int j = 0; j < nv; ++j) H_reg(k * nv + j, k * nv + j) += ra[j];
  for (int bi = 0; bi < N; ++bi)
    for (int bj = 0; bj < N; ++bj) {
      const double c = dt * dt * (N - std::max(bi, bj));
      for (int j = 0; j < nv; ++j) H_reg(bi * nv + j, bj * nv + j) += c * rv[j];
    }
  // The pull toward the plan: C' W C with C = Sv + Sq / planner_dt.
  if (s.planner.horizon > 0.0 && s.planner.weight > 0.0) {
    w_plan = s.planner.weight * rv;
    C_plan = Sv + Sq / s.planner.dt;
    Vector wr(n);
    for (int k = 0; k < N; ++k) wr.segment(k * nv, nv) = w_plan;
    H_plan = C_plan.transpose() * wr.asDiagonal() * C_plan;
  }
  // D' R_j D of sum_{k=0..N-1} |a_k - a_{k-1}|^2_{R_j}: block tridiagonal,
  // diagonal 2 R_j except R_j on the last block (a_{N-1} enters one
  // difference only), off-diagonal -R_j. The a_{-1} part is the gradient
  // -R_j a_{-1} on block 0 (build_cost).
  for (int k = 0; k < N; ++k)
    for (int j = 0; j < nv; ++j) {
      const int r = k * nv + j;
      H_reg(r, r) += (k + 1 < N ? 2.0 : 1.0) * rj[j];
      if (k + 1 < N) {
        H_reg(r, r + nv) -= rj[j];
        H_reg(r + nv, r) -= rj[j];
      }
    }
}

LevelData::LevelData(const LevelModel& model) {
  const int N = model.N, nv = model.nv, n = model.n;
  yref = Vector::Zero(12 * N);
  sat_scale = Vector::Ones(2 * N);
  w = Vector::Zero(12 * N);
  residual = Vector::Zero(12 * N);
  high_mask.assign(N, std::array<bool, 6>{});
  phase.assign(N, 0);
  q_free = Vector::Zero(n);
  v_free = Vector::Zero(n);
  qp = QpProblem(n, model.m);
  qp.A.topRows(n) = model.Sq;
  qp.A.middleRows(n, n) = model.Sv;
  // The joint rows are never written again: tell the solver (the priority
  // rows below them change every step).
  qp.unchanged_rows = model.m_joint;

  Hs = Matrix::Zero(n, n);
  Gs = Matrix::Zero(12, n);
  Gr = RowMatrix::Zero(12, n);
  rs = Vector::Zero(12);
  Mp = Matrix::Zero(nv, nv);
  Ma = Matrix::Zero(nv, nv);
  Mb = Matrix::Zero(nv, nv);
  Mc = Matrix::Zero(nv, nv);
  WJ = Matrix6x::Zero(6, nv);
  w_add = Vector::Zero(12 * N);
  qb = Vector::Zero(nv);
  vb = Vector::Zero(nv);
  Mff = Matrix::Zero(nv, nv);
  bff = Vector::Zero(nv);
  vff = Vector::Zero(nv);
  vff_sum = Vector::Zero(nv);
  llt_ff = Eigen::LLT<Matrix>(nv);
  s_plan = Vector::Zero(n);
}

Level::Level(const RobotModel& robot, const ControllerSettings& settings, int N, LevelRole role,
             bool priority_rows, const QpSolverFactory& make_solver)
    : model_(robot, settings, N, role, priority_rows), data_(model_) {
  QpSettings qs;
  qs.max_iterations = settings.qp.max_iterations;
  qs.hot_start = settings.qp.hot_start;
  solver_ = make_solver();
  solver_->setup(model_.n, model_.m, qs);
  result_ = solver_->make_result();
}

void Level::build(const Horizon& h, double t, const Eigen::Ref<const Vector>& q0,
                  const Eigen::Ref<const Vector>& v0, const Matrix3& R0,
                  const TaskReference& reference, const Eigen::Ref<const Vector>& a0_lb,
                  const Eigen::Ref<const Vector>& a0_ub, const Eigen::Ref<const Vector>& a_prev) {
  build_constraints(h, q0, v0, a0_lb, a0_ub);
  build_targets(h, t, reference, R0);
  build_cost(h, a_prev);
}

void Level::build_constraints(const Horizon& h, const Eigen::Ref<const Vector>& q0,
                              const Eigen::Ref<const Vector>& v0,
                              const Eigen::Ref<const Vector>& a0_lb,
                              const Eigen::Ref<const Vector>& a0_ub) {
  assert(h.N == model_.N && h.nv == model_.nv);
  build_joint_constraints(model_, data_, h, q0, v0, a0_lb, a0_ub);
}

void Level::build_targets(const Horizon& h, double t, const TaskReference& reference,
                          const Matrix3& R0) {
  detail::build_targets(model_, data_, h, t, reference, R0);
}

void Level::take_targets(const Level& base, const TaskReference& reference) {
  // The saturated targets depend on the role only for the weighted mpc.
  assert(base.model_.N == model_.N && model_.role != LevelRole::Weighted &&
         base.model_.role != LevelRole::Weighted);
  detail::take_targets(model_, data_, base.data_, reference);
}

void Level::build_cost(const Horizon& h, const Eigen::Ref<const Vector>& a_prev) {
  detail::build_cost(model_, data_, h, a_prev);
}

void Level::build_cost_on(const Level& base, const Horizon& h,
                          const Eigen::Ref<const Vector>& a_prev) {
  assert(base.model_.N == model_.N && base.model_.nv == model_.nv);
  detail::build_cost_on(model_, data_, h, base.data_, a_prev);
}

void Level::pose_errors(const Horizon& h, const Eigen::Ref<const Vector>& a,
                        Eigen::Ref<Vector> e) const {
  detail::pose_errors(data_, h, a, e);
}

void Level::set_priority(const Horizon& h, const Eigen::Ref<const Vector>& e_star) {
  detail::set_priority(model_, h, data_, e_star);
}

QpStatus Level::solve() noexcept { return solver_->solve(data_.qp, result_); }

}  // namespace hmpc::detail
