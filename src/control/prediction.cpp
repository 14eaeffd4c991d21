#include "prediction.hpp"

#include <cassert>

namespace hmpc::detail {
namespace {

bool model_is_fixed(const Horizon& h) {
  for (int k = 1; k < h.N; ++k)
    if (!(h.J[k].array() == h.J[0].array()).all() ||
        !(h.Jdot[k].array() == h.Jdot[0].array()).all())
      return false;
  return true;
}

// Block (k, j), j < k, of the pose and velocity rows (docs/formulation.md):
//   pose: dt^2 (JC_k - JC_{j+1}) + dt^2/2 J_j
//   vel:  dt J_j + dt^2 (JdC_k - JdC_{j+1})
void build_varying(Horizon& h, double dt) {
  const double dt2 = dt * dt;
  const int nv = h.nv;
  h.JC[0].setZero();
  h.JdC[0].setZero();
  for (int k = 0; k < h.N; ++k) {
    h.JC[k + 1] = h.JC[k] + h.J[k];
    h.JdC[k + 1] = h.JdC[k] + h.Jdot[k];
  }
  // Row by row of G (row-major: each row's blocks are contiguous), reading
  // the 6 x nv column-major J's with stride 6.
  const double half_dt2 = 0.5 * dt2;
  for (int k = 1; k <= h.N; ++k)
    for (int r = 0; r < 6; ++r) {
      double* pose = h.G.row(12 * (k - 1) + r).data();
      double* vel = h.G.row(12 * (k - 1) + 6 + r).data();
      const double* JCk = h.JC[k].data() + r;
      const double* JdCk = h.JdC[k].data() + r;
      for (int j = 0; j < k; ++j) {
        const double* JCj = h.JC[j + 1].data() + r;
        const double* JdCj = h.JdC[j + 1].data() + r;
        const double* Jj = h.J[j].data() + r;
        double* p = pose + j * nv;
        double* v = vel + j * nv;
        for (int c = 0; c < nv; ++c) {
          p[c] = dt2 * (JCk[6 * c] - JCj[6 * c]) + half_dt2 * Jj[6 * c];
          v[c] = dt * Jj[6 * c] + dt2 * (JdCk[6 * c] - JdCj[6 * c]);
        }
      }
    }
}

// J_k = J, Jdot_k = Jdot: JC_k = k J, and block (k, j) depends on m = k - j
// only (Toeplitz): pose dt^2 (m - 1/2) J, vel dt J + dt^2 (m - 1) Jdot.
void build_fixed(Horizon& h, double dt) {
  const double dt2 = dt * dt;
  const int nv = h.nv;
  const Matrix6x& J = h.J[0];
  const Matrix6x& Jd = h.Jdot[0];
  for (int k = 0; k <= h.N; ++k) {
    h.JC[k] = double(k) * J;
    h.JdC[k] = double(k) * Jd;
  }
  if (!h.keep_G) return;
  for (int k = 1; k <= h.N; ++k)
    for (int j = 0; j < k; ++j) {
      const double m = k - j;
      h.G.block(12 * (k - 1), j * nv, 6, nv) = (dt2 * (m - 0.5)) * J;
      h.G.block(12 * (k - 1) + 6, j * nv, 6, nv) = dt * J + (dt2 * (m - 1.0)) * Jd;
    }
}

}  // namespace

Horizon::Horizon(int N_, int nv_, bool keep_G_) : N(N_), nv(nv_), n(N_ * nv_), keep_G(keep_G_) {
  assert(N >= 1 && nv >= 1);
  J.assign(N, Matrix6x::Zero(6, nv));
  Jdot.assign(N, Matrix6x::Zero(6, nv));
  JC.assign(N + 1, Matrix6x::Zero(6, nv));
  JdC.assign(N + 1, Matrix6x::Zero(6, nv));
  G = RowMatrix::Zero(12 * N, n);
  y0 = Vector::Zero(12 * N);
}

void build_prediction(Horizon& h, double dt, const Eigen::Ref<const Vector>& v0,
                      const Vector3& p0) {
  // A one-step horizon (hqp) is never `fixed`: its cost is built from G by
  // the reference rank update.
  h.fixed = h.N > 1 && model_is_fixed(h);
  if (h.fixed)
    build_fixed(h, dt);
  else
    build_varying(h, dt);
  h.y0.setZero();
  for (int k = 1; k <= h.N; ++k) {
    auto pose = h.y0.segment<6>(12 * (k - 1));
    auto vel = h.y0.segment<6>(12 * (k - 1) + 6);
    pose.noalias() = dt * h.JC[k] * v0;
    pose.head<3>() += p0;
    vel.noalias() = h.J[0] * v0;
    vel.noalias() += dt * h.JdC[k] * v0;
  }
}

void rollout(double dt, const Eigen::Ref<const Vector>& a, Matrix& q, Matrix& v, Matrix& acc) {
  const int nv = static_cast<int>(acc.rows()), N = static_cast<int>(acc.cols());
  assert(a.size() == N * nv && q.cols() == N + 1 && v.cols() == N + 1);
  for (int k = 0; k < N; ++k) {
    acc.col(k) = a.segment(k * nv, nv);
    q.col(k + 1) = q.col(k) + dt * v.col(k) + (0.5 * dt * dt) * acc.col(k);
    v.col(k + 1) = v.col(k) + dt * acc.col(k);
  }
}

}  // namespace hmpc::detail
