#include "constraints.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

namespace hmpc::detail {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

void build_joint_constraints(const LevelModel& model, LevelData& data, const Horizon& h,
                             const Eigen::Ref<const Vector>& q0, const Eigen::Ref<const Vector>& v0,
                             const Eigen::Ref<const Vector>& a0_lb,
                             const Eigen::Ref<const Vector>& a0_ub) {
  const double dt = model.dt;
  const int N = model.N, nv = model.nv, n = model.n;
  const JointLimits& L = model.limits;
  QpProblem& qp = data.qp;
  for (int k = 0; k < N; ++k) {
    qp.lb.segment(k * nv, nv) = -L.a_max;
    qp.ub.segment(k * nv, nv) = L.a_max;
  }
  qp.lb.head(nv) = a0_lb;
  qp.ub.head(nv) = a0_ub;
  // Rows q_k, v_k within the limits, widened where needed to contain the
  // braking rollout: braking is then always feasible, so the QP is feasible
  // from every state (also one outside the limits).
  data.qb = q0;
  data.vb = v0;
  for (int k = 1; k <= N; ++k) {
    for (int j = 0; j < nv; ++j) {
      const double a = std::clamp(-data.vb[j] / dt, k == 1 ? a0_lb[j] : -L.a_max[j],
                                  k == 1 ? a0_ub[j] : L.a_max[j]);
      data.qb[j] += data.vb[j] * dt + 0.5 * a * dt * dt;
      data.vb[j] += a * dt;
      const int r = (k - 1) * nv + j;
      const double qfree = q0[j] + k * dt * v0[j];
      data.q_free[r] = qfree;
      data.v_free[r] = v0[j];
      qp.lbA[r] = std::min(L.q_min[j], data.qb[j]) - qfree;
      qp.ubA[r] = std::max(L.q_max[j], data.qb[j]) - qfree;
      qp.lbA[n + r] = std::min(-L.v_max[j], data.vb[j]) - v0[j];
      qp.ubA[n + r] = std::max(L.v_max[j], data.vb[j]) - v0[j];
    }
  }
  if (model.priority_rows) {
    assert(!h.fixed || h.keep_G);
    for (int k = 0; k < N; ++k)
      qp.A.block(model.m_joint + 6 * k, 0, 6, n) = h.G.block(12 * k, 0, 6, n);
    qp.lbA.tail(6 * N).setConstant(-kInf);
    qp.ubA.tail(6 * N).setConstant(kInf);
  }
}

void pose_errors(const LevelData& data, const Horizon& h, const Eigen::Ref<const Vector>& a,
                 Eigen::Ref<Vector> e) {
  assert(a.size() == h.n && e.size() == 6 * h.N);
  assert(!h.fixed || h.keep_G);
  for (int k = 0; k < h.N; ++k) {
    e.segment<6>(6 * k).noalias() = h.G.block(12 * k, 0, 6, h.n) * a;
    e.segment<6>(6 * k) += h.y0.segment<6>(12 * k) - data.yref.segment<6>(12 * k);
  }
}

void set_priority(const LevelModel& model, const Horizon& h, LevelData& data,
                  const Eigen::Ref<const Vector>& e_star) {
  assert(model.priority_rows && e_star.size() == 6 * model.N);
  const double tol = model.hierarchy.priority_tolerance;
  const bool inequality = model.hierarchy.priority == PriorityMode::Inequality;
  const double row_scale = model.dt * model.dt;
  // The noise band's factor per direction: margin_sigmas |J0_i| (zero
  // without stated noise).
  std::array<double, 6> band_per_rad{};
  if (inequality && (model.noise_q > 0.0 || model.noise_v > 0.0))
    for (int i = 0; i < 6; ++i) band_per_rad[i] = model.noise_sigmas * h.J[0].row(i).norm();
  QpProblem& qp = data.qp;
  for (int k = 0; k < model.N; ++k)
    for (int i = 0; i < 6; ++i) {
      const int r = model.m_joint + 6 * k + i;
      if (!data.high_mask[k][i]) {
        // Unbounded row: it can never bind, and zeroed it costs the
        // (sparse) constraint products nothing.
        qp.A.row(r).setZero();
        qp.lbA[r] = -kInf;
        qp.ubA[r] = kInf;
        continue;
      }
      // Row value is G_r a; the error is G_r a + c_r with c = y0 - yref.
      const double c = data.residual[12 * k + i];
      const double es = e_star[6 * k + i];
      // e in [e* - room, e*] (e* >= 0) or [e*, e* + room]: the equality at
      // room 0, the inequality |e| <= |e*| at room 2 |e*| (no band).
      const double band = band_per_rad[i] * (model.noise_q + (k + 1) * model.dt * model.noise_v);
      const double room = inequality ? 2.0 * std::max(std::abs(es) - band, 0.0) : 0.0;
      qp.lbA[r] = (es >= 0.0 ? es - room : es) - tol - c;
      qp.ubA[r] = (es >= 0.0 ? es : es + room) + tol - c;
      // Every priority row rescaled to norm dt^2 (that of dt^2 J with a unit
      // Jacobian row): the same constraint, but a row near a singularity,
      // whose norm falls far below that, does not sit in the working set
      // next to well-scaled ones (active-set solvers then stop with
      // numerical errors); unit norm would make the KKT check's absolute
      // tolerance reject answers (docs/formulation.md, section 5).
      const double nrm = qp.A.row(r).norm() / row_scale;
      if (nrm > 0.0) {
        qp.A.row(r) /= nrm;
        qp.lbA[r] /= nrm;
        qp.ubA[r] /= nrm;
      }
    }
}

}  // namespace hmpc::detail
