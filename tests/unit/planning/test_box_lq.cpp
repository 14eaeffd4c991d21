// The trajectory optimiser's subproblem (src/planning/box_lq.hpp) against
// other algorithms on the same problem, condensed onto the inputs: each
// Newton direction of its Riccati recursion against a dense solve of the
// same Newton system (both builds of the dense kernels, sizes that reach
// their blocked paths); its answer against a dense Cholesky solve where no
// box binds, and against the dual active-set QP solver where boxes on
// inputs and states bind.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>

#include "hmpc/math/dense_kernels.hpp"
#include "hmpc/qp/qp.hpp"
#include "planning/box_lq.hpp"

using namespace hmpc;

namespace {

/// A seeded random problem of nv joints over K periods of dt s, boxes of
/// half-width `box` (the same on every state and input component) around 0,
/// a start x0 within 0.05 of 0.
struct RandomLq {
  int nv, K;
  double dt;
  BoxLq lq;
  Vector x0;

  /// c of size about c_scale, R in [r_min, 11 r_min].
  RandomLq(int nv_, int K_, double dt_, double box, double c_scale, double r_min, unsigned seed)
      : nv(nv_), K(K_), dt(dt_), lq(nv_, K_, dt_) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n01;
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (int k = 1; k <= K; ++k) {
      Matrix J(nv + 2, nv);
      for (Eigen::Index i = 0; i < J.size(); ++i) J.data()[i] = n01(rng);
      lq.Qq[k] = J.transpose() * J;  // positive semidefinite, as Gauss-Newton's
      // On the positions only, as the optimiser's Gauss-Newton model.
      for (int i = 0; i < nv; ++i) lq.c[k][i] = c_scale * n01(rng);
      lq.xlo[k] = Vector::Constant(2 * nv, -box);
      lq.xhi[k] = Vector::Constant(2 * nv, box);
    }
    for (int i = 0; i < nv; ++i) lq.R[i] = r_min * (1.0 + 10.0 * u01(rng));
    lq.ulo = Vector::Constant(nv, -box);
    lq.uhi = Vector::Constant(nv, box);
    x0 = Vector::Zero(2 * nv);
    for (int i = 0; i < 2 * nv; ++i) x0[i] = 0.05 * (2.0 * u01(rng) - 1.0);
  }

  Matrix A() const {
    Matrix a = Matrix::Identity(2 * nv, 2 * nv);
    a.topRightCorner(nv, nv).diagonal().setConstant(dt);
    return a;
  }
  Matrix B() const {
    Matrix b = Matrix::Zero(2 * nv, nv);
    b.topRows(nv).diagonal().setConstant(0.5 * dt * dt);
    b.bottomRows(nv).diagonal().setConstant(dt);
    return b;
  }

  /// The states x_1..x_K stacked (2 nv K) = Phi x0 + Gam u, u = [u_0; ..; u_{K-1}].
  void condensed(Matrix& Phi, Matrix& Gam) const {
    const int nx = 2 * nv;
    const Matrix a = A(), b = B();
    Phi = Matrix::Zero(nx * K, nx);
    Gam = Matrix::Zero(nx * K, nv * K);
    Matrix Ak = Matrix::Identity(nx, nx);
    for (int k = 0; k < K; ++k) {
      Ak = a * Ak;
      Phi.middleRows(k * nx, nx) = Ak;
      for (int j = 0; j <= k; ++j) {
        Matrix M = b;
        for (int i = j; i < k; ++i) M = a * M;
        Gam.block(k * nx, j * nv, nx, nv) = M;
      }
    }
  }

  /// The cost in the inputs: 1/2 u' H u + g' u + const.
  void condensed_cost(Matrix& H, Vector& g, Matrix& Phi, Matrix& Gam) const {
    condensed(Phi, Gam);
    const int nx = 2 * nv;
    Matrix Q = Matrix::Zero(nx * K, nx * K);
    Vector c(nx * K);
    for (int k = 0; k < K; ++k) {
      Q.block(k * nx, k * nx, nv, nv) = lq.Qq[k + 1];
      c.segment(k * nx, nx) = lq.c[k + 1];
    }
    H = Gam.transpose() * Q * Gam;
    for (int k = 0; k < K; ++k) H.diagonal().segment(k * nv, nv) += lq.R;
    g = Gam.transpose() * (Q * Phi * x0 + c);
  }

  /// A start that meets the dynamics: u = 0 rolled out from x0.
  void start(Matrix& x, Matrix& u) const {
    x = Matrix::Zero(2 * nv, K + 1);
    u = Matrix::Zero(nv, K);
    x.col(0) = x0;
    for (int k = 0; k < K; ++k) x.col(k + 1) = A() * x.col(k);
  }
};

Vector stacked(const Matrix& u) { return Eigen::Map<const Vector>(u.data(), u.size()); }

}  // namespace

// Boxes no answer reaches: the interior-point answer is the unconstrained
// optimum of the condensed cost, and its states are the rollout of its
// inputs.
TEST(BoxLq, WithoutBindingBoxesItIsTheCondensedProblemsOptimum) {
  for (int nv : {1, 3, 6, 7}) {
    for (unsigned seed : {1u, 2u, 3u}) {
      RandomLq p(nv, 12, 0.05, 1e3, 0.3, 0.1, seed);
      Matrix H, Phi, Gam;
      Vector g;
      p.condensed_cost(H, g, Phi, Gam);
      const Vector u_ref = -H.llt().solve(g);
      const Vector x_ref = Phi * p.x0 + Gam * u_ref;
      // The optimum must be well inside the boxes, or this is the next test.
      ASSERT_LT(std::max(u_ref.lpNorm<Eigen::Infinity>(), x_ref.lpNorm<Eigen::Infinity>()), 1e2);
      Matrix x, u;
      p.start(x, u);
      ASSERT_TRUE(p.lq.solve(x, u, 1e-12, 200)) << "nv " << nv << " seed " << seed;
      const Vector us = stacked(u);
      EXPECT_LE((us - u_ref).lpNorm<Eigen::Infinity>(),
                1e-6 * (1.0 + u_ref.lpNorm<Eigen::Infinity>()))
          << "nv " << nv << " seed " << seed;
      const Vector xs = Phi * p.x0 + Gam * us;
      for (int k = 0; k < p.K; ++k)
        EXPECT_LE((x.col(k + 1) - xs.segment(k * 2 * nv, 2 * nv)).lpNorm<Eigen::Infinity>(), 1e-9)
            << "nv " << nv << " seed " << seed << " k " << k;
    }
  }
}

// Boxes that bind on inputs and states: the answer is the dual active-set
// solver's on the condensed QP (inputs boxed, states as general rows).
TEST(BoxLq, WithBindingBoxesItAgreesWithTheActiveSetSolver) {
  for (int nv : {2, 6}) {
    for (unsigned seed : {4u, 5u, 6u}) {
      RandomLq p(nv, 10, 0.1, 1.0, 3.0, 0.01, seed);
      Matrix H, Phi, Gam;
      Vector g;
      p.condensed_cost(H, g, Phi, Gam);
      const int n = nv * p.K, m = 2 * nv * p.K;
      QpProblem qp(n, m);
      qp.H = H;
      qp.g = g;
      for (int k = 0; k < p.K; ++k) {
        qp.lb.segment(k * nv, nv) = p.lq.ulo;
        qp.ub.segment(k * nv, nv) = p.lq.uhi;
      }
      qp.A = Gam;
      const Vector free = Phi * p.x0;
      for (int k = 0; k < p.K; ++k) {
        qp.lbA.segment(k * 2 * nv, 2 * nv) = p.lq.xlo[k + 1] - free.segment(k * 2 * nv, 2 * nv);
        qp.ubA.segment(k * 2 * nv, 2 * nv) = p.lq.xhi[k + 1] - free.segment(k * 2 * nv, 2 * nv);
      }
      auto solver = make_qp_solver(QpBackend::DualActiveSet);
      QpSettings settings;
      solver->setup(n, m, settings);
      QpResult r = solver->make_result();
      ASSERT_EQ(solver->solve(qp, r), QpStatus::Solved) << "nv " << nv << " seed " << seed;
      // The problem must bind, or this test is the one above.
      const Vector ax = qp.A * r.x;
      int active = 0;
      for (int i = 0; i < n; ++i)
        active += (r.x[i] <= qp.lb[i] + 1e-9 || r.x[i] >= qp.ub[i] - 1e-9) ? 1 : 0;
      for (int i = 0; i < m; ++i)
        active += (ax[i] <= qp.lbA[i] + 1e-9 || ax[i] >= qp.ubA[i] - 1e-9) ? 1 : 0;
      ASSERT_GE(active, 2) << "nv " << nv << " seed " << seed;

      Matrix x, u;
      p.start(x, u);
      ASSERT_TRUE(p.lq.solve(x, u, 1e-12, 200)) << "nv " << nv << " seed " << seed;
      // The same optimum: the same cost to 1e-9 of its scale, the same
      // inputs to 1e-4 (the interior point stops mu ~ 1e-12 inside the
      // bounds that bind, and H is ill-conditioned).
      const Vector us = stacked(u);
      const double f_ipm = 0.5 * us.dot(H * us) + g.dot(us);
      const double f_qp = 0.5 * r.x.dot(H * r.x) + g.dot(r.x);
      EXPECT_LE(std::abs(f_ipm - f_qp), 1e-9 * (1.0 + std::abs(f_qp)))
          << "nv " << nv << " seed " << seed;
      EXPECT_LE((us - r.x).lpNorm<Eigen::Infinity>(), 1e-4) << "nv " << nv << " seed " << seed;
      // The answer keeps the boxes.
      for (int k = 0; k < p.K; ++k) {
        EXPECT_TRUE((u.col(k).array() >= p.lq.ulo.array()).all() &&
                    (u.col(k).array() <= p.lq.uhi.array()).all());
        EXPECT_TRUE((x.col(k + 1).array() >= p.lq.xlo[k + 1].array()).all() &&
                    (x.col(k + 1).array() <= p.lq.xhi[k + 1].array()).all());
      }
    }
  }
}

// The Riccati recursion's direction is the dense Newton system's: with d =
// T du (T: the inputs into the flat layout [u_k; x_{k+1}], the states by
// the condensed rollout), (T' (H + diag D) T) du = -T' rhs. A factor that
// dropped or mis-scaled a term of the cost-to-go fails here at once, not
// only through the interior point's convergence.
TEST(BoxLq, EachNewtonDirectionIsTheDenseNewtonSystemsSolution) {
  const KernelIsa supported = supported_kernel_isa();
  for (KernelIsa isa : {KernelIsa::Baseline, supported}) {
    set_kernel_isa(isa);
    for (int nv : {1, 3, 6, 9, 12}) {
      for (unsigned seed : {7u, 8u}) {
        RandomLq p(nv, 9, 0.05, 1.0, 1.0, 0.1, seed);
        const int nx = 2 * nv, K = p.K, n = K * (nx + nv);
        std::mt19937 rng(seed + 100);
        std::uniform_real_distribution<double> u01(0.0, 1.0);
        std::normal_distribution<double> n01;
        Vector D(n), rhs(n);
        for (int i = 0; i < n; ++i) {
          D[i] = std::pow(10.0, -3.0 + 4.0 * u01(rng));  // 1e-3 .. 10, as the barrier's
          rhs[i] = n01(rng);
        }
        Vector d = Vector::Zero(n);
        ASSERT_TRUE(p.lq.newton_direction(D, rhs, d)) << "nv " << nv << " seed " << seed;

        Matrix Phi, Gam;
        p.condensed(Phi, Gam);
        Matrix T = Matrix::Zero(n, nv * K), Hf = Matrix::Zero(n, n);
        for (int k = 0; k < K; ++k) {
          const int o = k * (nx + nv);
          T.block(o, k * nv, nv, nv).setIdentity();
          T.middleRows(o + nv, nx) = Gam.middleRows(k * nx, nx);
          Hf.block(o, o, nv, nv).diagonal() = p.lq.R;
          Hf.block(o + nv, o + nv, nv, nv) = p.lq.Qq[k + 1];
        }
        Hf.diagonal() += D;
        const Matrix M = T.transpose() * Hf * T;
        const Vector d_ref = T * (-M.llt().solve(T.transpose() * rhs));
        EXPECT_LE((d - d_ref).lpNorm<Eigen::Infinity>(),
                  1e-9 * (1.0 + d_ref.lpNorm<Eigen::Infinity>()))
            << "nv " << nv << " seed " << seed << " isa " << static_cast<int>(isa);
      }
    }
  }
  set_kernel_isa(KernelIsa::Avx2Fma);  // back to the supported build
}
