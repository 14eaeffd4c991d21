// QP layer: both backends against the KKT conditions and against QPs whose
// optimum and multipliers are known by construction, cross-checked against
// each other; hot start, statuses and the reset-after-failure policy.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <tuple>

#include "hmpc/qp/qp.hpp"
#include "support/counting_new.hpp"

namespace hmpc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A strictly convex QP with a known optimum x* and multipliers (qpOASES
/// convention H x + g = A^T yA + yB, y > 0 at a lower bound, y < 0 at an upper
/// one). The active set satisfies LICQ (at most n - 1 active rows, random
/// dense A) and strict complementarity (|y| >= 0.2 on active rows), so x* and
/// y* are unique.
struct KnownQp {
  QpProblem p;
  Vector x, y;
  int active = 0;
};

KnownQp make_known_qp(std::mt19937& rng, int n, int m) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  KnownQp q;
  q.p = QpProblem(n, m);
  Matrix M = Matrix::NullaryExpr(n, n, [&] { return N(rng); });
  q.p.H = M * M.transpose() / n + 0.1 * Matrix::Identity(n, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) q.p.A(i, j) = N(rng);
  q.x = Vector::NullaryExpr(n, [&] { return 2.0 * U(rng) - 1.0; });
  q.y = Vector::Zero(n + m);
  const Vector Ax = q.p.A * q.x;
  int budget = n - 1;  // active rows allowed (LICQ)
  auto dual = [&] { return 0.2 + U(rng); };
  // General constraints first so that several of them are active.
  for (int i = 0; i < m; ++i) {
    const double r = U(rng);
    const double gap1 = 0.1 + U(rng), gap2 = 0.1 + U(rng);
    if (r < 0.3 && budget > 0) {  // lower side active
      q.p.lbA[i] = Ax[i];
      q.p.ubA[i] = U(rng) < 0.3 ? kInf : Ax[i] + gap1;
      q.y[n + i] = dual();
      --budget;
    } else if (r < 0.55 && budget > 0) {  // upper side active
      q.p.ubA[i] = Ax[i];
      q.p.lbA[i] = U(rng) < 0.3 ? -kInf : Ax[i] - gap1;
      q.y[n + i] = -dual();
      --budget;
    } else if (r < 0.6 && budget > 0) {  // equality, multiplier of either sign
      q.p.lbA[i] = q.p.ubA[i] = Ax[i];
      q.y[n + i] = (U(rng) < 0.5 ? -1.0 : 1.0) * dual();
      --budget;
    } else {
      q.p.lbA[i] = U(rng) < 0.2 ? -kInf : Ax[i] - gap1;
      q.p.ubA[i] = U(rng) < 0.2 ? kInf : Ax[i] + gap2;
    }
  }
  for (int i = 0; i < n; ++i) {
    const double r = U(rng);
    const double gap = 0.1 + U(rng);
    if (r < 0.25 && budget > 0) {
      q.p.lb[i] = q.x[i];
      q.p.ub[i] = q.x[i] + gap;
      q.y[i] = dual();
      --budget;
    } else if (r < 0.5 && budget > 0) {
      q.p.ub[i] = q.x[i];
      q.p.lb[i] = q.x[i] - gap;
      q.y[i] = -dual();
      --budget;
    } else {
      q.p.lb[i] = U(rng) < 0.2 ? -kInf : q.x[i] - gap;
      q.p.ub[i] = U(rng) < 0.2 ? kInf : q.x[i] + 0.1 + U(rng);
    }
  }
  q.active = n - 1 - budget;
  q.p.g = q.p.A.transpose() * q.y.tail(m) + q.y.head(n) - q.p.H * q.x;
  return q;
}

struct Kkt {
  double stationarity = 0, primal = 0, dual_sign = 0, complementarity = 0;
};

/// KKT residuals of (x, y) for problem p, sign convention of qp.hpp.
Kkt kkt(const QpProblem& p, const Vector& x, const Vector& y) {
  const int n = p.n(), m = p.m();
  Kkt k;
  const Vector r = p.H * x + p.g - p.A.transpose() * y.tail(m) - y.head(n);
  k.stationarity = r.lpNorm<Eigen::Infinity>();
  const Vector Ax = p.A * x;
  auto side = [&](double v, double lo, double hi, double mult) {
    k.primal = std::max({k.primal, lo - v, v - hi});
    // y > 0 belongs to the lower side, y < 0 to the upper side.
    if (mult > 0) {
      k.dual_sign = std::max(k.dual_sign, std::isinf(lo) ? mult : 0.0);
      if (!std::isinf(lo)) k.complementarity = std::max(k.complementarity, mult * (v - lo));
    } else if (mult < 0) {
      k.dual_sign = std::max(k.dual_sign, std::isinf(hi) ? -mult : 0.0);
      if (!std::isinf(hi)) k.complementarity = std::max(k.complementarity, -mult * (hi - v));
    }
  };
  for (int i = 0; i < n; ++i) side(x[i], p.lb[i], p.ub[i], y[i]);
  for (int i = 0; i < m; ++i) side(Ax[i], p.lbA[i], p.ubA[i], y[n + i]);
  return k;
}

class QpBackendTest : public ::testing::TestWithParam<QpBackend> {};

TEST_P(QpBackendTest, RandomQpsMeetKktAndKnownOptimum) {
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> dn(5, 60), dm(0, 80);
  int total_active = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = dn(rng), m = dm(rng);
    const KnownQp q = make_known_qp(rng, n, m);
    total_active += q.active;
    auto solver = make_qp_solver(GetParam());
    QpSettings s;
    s.max_iterations = 1000;
    s.tolerance = 1e-10;
    solver->setup(n, m, s);
    QpResult r = solver->make_result();
    ASSERT_EQ(solver->solve(q.p, r), QpStatus::Solved)
        << "trial " << trial << " n " << n << " m " << m;
    EXPECT_EQ(r.status, QpStatus::Solved);
    const Kkt k = kkt(q.p, r.x, r.y);
    const double scale = 1.0 + q.p.g.lpNorm<Eigen::Infinity>();
    EXPECT_LT(k.stationarity, 1e-7 * scale) << "trial " << trial;
    EXPECT_LT(k.primal, 1e-7) << "trial " << trial;
    EXPECT_LT(k.dual_sign, 1e-7) << "trial " << trial;
    EXPECT_LT(k.complementarity, 1e-7) << "trial " << trial;
    EXPECT_LT((r.x - q.x).lpNorm<Eigen::Infinity>(), 1e-6) << "trial " << trial;
    EXPECT_LT((r.y - q.y).lpNorm<Eigen::Infinity>(), 1e-5) << "trial " << trial;
    const double obj = 0.5 * q.x.dot(q.p.H * q.x) + q.p.g.dot(q.x);
    EXPECT_NEAR(r.objective, obj, 1e-6 * (1.0 + std::abs(obj)));
    EXPECT_GE(r.iterations, 0);
  }
  EXPECT_GT(total_active, 40 * 5);  // the active sets are far from empty
}

TEST(QpCrossCheck, QpOasesAgreesWithProxSuite) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> dn(5, 60), dm(0, 80);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = dn(rng), m = dm(rng);
    KnownQp q = make_known_qp(rng, n, m);
    // Move g off the constructed optimum so the answer is not built in.
    std::normal_distribution<double> N(0.0, 1.0);
    for (int i = 0; i < n; ++i) q.p.g[i] += 0.3 * N(rng);
    QpSettings s;
    s.max_iterations = 1000;
    s.tolerance = 1e-10;
    auto a = make_qp_solver(QpBackend::QpOases), b = make_qp_solver(QpBackend::ProxSuite);
    a->setup(n, m, s);
    b->setup(n, m, s);
    QpResult ra = a->make_result(), rb = b->make_result();
    ASSERT_EQ(a->solve(q.p, ra), QpStatus::Solved);
    ASSERT_EQ(b->solve(q.p, rb), QpStatus::Solved);
    EXPECT_LT((ra.x - rb.x).lpNorm<Eigen::Infinity>(), 1e-6) << "trial " << trial;
    EXPECT_LT((ra.y - rb.y).lpNorm<Eigen::Infinity>(), 1e-5) << "trial " << trial;
    EXPECT_NEAR(ra.objective, rb.objective, 1e-7 * (1.0 + std::abs(ra.objective)));
  }
}

/// A slowly drifting sequence, as between MPC steps: every matrix moves.
std::vector<QpProblem> drifting_sequence(int n, int m, int steps, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  KnownQp q = make_known_qp(rng, n, m);
  std::vector<QpProblem> seq;
  QpProblem p = q.p;
  for (int k = 0; k < steps; ++k) {
    seq.push_back(p);
    Matrix E = Matrix::NullaryExpr(n, n, [&] { return N(rng); });
    p.H += 1e-3 * (E + E.transpose());
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) p.A(i, j) += 1e-3 * N(rng);
    for (int i = 0; i < n; ++i) p.g[i] += 1e-2 * N(rng);
    for (int i = 0; i < n; ++i) {
      const double d = 1e-3 * N(rng);
      p.lb[i] += d;
      p.ub[i] += d;
    }
  }
  return seq;
}

TEST_P(QpBackendTest, HotStartMatchesColdAndSavesIterations) {
  const int n = 40, m = 60, steps = 30;
  const auto seq = drifting_sequence(n, m, steps, 99);
  QpSettings hot_s, cold_s;
  hot_s.max_iterations = cold_s.max_iterations = 1000;
  hot_s.tolerance = cold_s.tolerance = 1e-10;
  cold_s.hot_start = false;
  auto hot = make_qp_solver(GetParam()), cold = make_qp_solver(GetParam());
  hot->setup(n, m, hot_s);
  cold->setup(n, m, cold_s);
  QpResult rh = hot->make_result(), rc = cold->make_result();
  long hot_iters = 0, cold_iters = 0;
  for (int k = 0; k < steps; ++k) {
    ASSERT_EQ(hot->solve(seq[k], rh), QpStatus::Solved) << "step " << k;
    ASSERT_EQ(cold->solve(seq[k], rc), QpStatus::Solved) << "step " << k;
    EXPECT_LT((rh.x - rc.x).lpNorm<Eigen::Infinity>(), 1e-6) << "step " << k;
    const Kkt kh = kkt(seq[k], rh.x, rh.y);
    EXPECT_LT(kh.stationarity, 1e-6) << "step " << k;
    EXPECT_LT(kh.primal, 1e-7) << "step " << k;
    if (k > 0) {  // the first solve is a cold start for both
      hot_iters += rh.iterations;
      cold_iters += rc.iterations;
    }
  }
  EXPECT_LE(hot_iters, cold_iters);
  EXPECT_GT(cold_iters, 0);
  ::testing::Test::RecordProperty("hot_iterations", static_cast<int>(hot_iters));
  ::testing::Test::RecordProperty("cold_iterations", static_cast<int>(cold_iters));
  std::printf("[%s] iterations over %d steps: hot %ld, cold %ld\n", to_string(GetParam()),
              steps - 1, hot_iters, cold_iters);
}

QpProblem infeasible_problem() {
  // x0 + x1 >= 10 with |x| <= 1.
  QpProblem p(3, 2);
  p.H.setIdentity();
  p.g << 1, -1, 0.5;
  p.lb.setConstant(-1);
  p.ub.setConstant(1);
  p.A << 1, 1, 0, 0, 1, 1;
  p.lbA << 10, -1;
  p.ubA << kInf, 1;
  return p;
}

TEST_P(QpBackendTest, InfeasibleIsAStatusAndTheNextProblemSolves) {
  auto solver = make_qp_solver(GetParam());
  QpSettings s;
  solver->setup(3, 2, s);
  QpResult r = solver->make_result();
  const QpStatus first = solver->solve(infeasible_problem(), r);
  if (GetParam() == QpBackend::ProxSuite) {
    // ProxQP's infeasibility certificate needs thousands of ALM iterations on
    // this problem (docs/qp.md): within the default cap it stops at the
    // cap. Never Solved; with a large cap it proves infeasibility.
    EXPECT_EQ(first, QpStatus::MaxIterations);
    s.max_iterations = 20000;
    solver->setup(3, 2, s);
    r = solver->make_result();
    EXPECT_EQ(solver->solve(infeasible_problem(), r), QpStatus::Infeasible);
  } else {
    EXPECT_EQ(first, QpStatus::Infeasible);
  }
  EXPECT_EQ(r.status, QpStatus::Infeasible);
  QpProblem ok = infeasible_problem();
  ok.lbA[0] = 1.5;  // reachable now, and active
  EXPECT_EQ(solver->solve(ok, r), QpStatus::Solved);
  EXPECT_LT(kkt(ok, r.x, r.y).stationarity, 1e-7);
  EXPECT_NEAR(r.x[0] + r.x[1], 1.5, 1e-7);
  EXPECT_GT(r.y[3], 0.0);  // lower side of constraint 0 is active
}

TEST_P(QpBackendTest, InvertedBoundsAreInfeasibleWithoutCallingTheSolver) {
  auto solver = make_qp_solver(GetParam());
  solver->setup(3, 2, QpSettings{});
  QpResult r = solver->make_result();
  QpProblem p = infeasible_problem();
  p.lbA[0] = 0.5;
  p.lb[2] = 2.0;  // > ub
  EXPECT_EQ(solver->solve(p, r), QpStatus::Infeasible);
}

TEST_P(QpBackendTest, IterationCapGivesMaxIterationsThenRecovers) {
  std::mt19937 rng(3);
  const KnownQp q = make_known_qp(rng, 30, 40);
  ASSERT_GT(q.active, 5);
  auto solver = make_qp_solver(GetParam());
  QpSettings s;
  s.max_iterations = 1;
  s.tolerance = 1e-10;
  solver->setup(30, 40, s);
  QpResult r = solver->make_result();
  EXPECT_EQ(solver->solve(q.p, r), QpStatus::MaxIterations);
  EXPECT_EQ(r.status, QpStatus::MaxIterations);
  EXPECT_TRUE(r.x.allFinite());
  EXPECT_GT((r.x - q.x).lpNorm<Eigen::Infinity>(), 1e-6);  // really not done
  // A generous cap (fresh setup): the same problem then solves.
  s.max_iterations = 1000;
  solver->setup(30, 40, s);
  r = solver->make_result();
  EXPECT_EQ(solver->solve(q.p, r), QpStatus::Solved);
  EXPECT_LT((r.x - q.x).lpNorm<Eigen::Infinity>(), 1e-6);
}

TEST_P(QpBackendTest, NonFiniteDataIsNumericalErrorThenRecovers) {
  std::mt19937 rng(5);
  const KnownQp q = make_known_qp(rng, 10, 8);
  auto solver = make_qp_solver(GetParam());
  QpSettings s;
  s.tolerance = 1e-10;
  solver->setup(10, 8, s);
  QpResult r = solver->make_result();
  ASSERT_EQ(solver->solve(q.p, r), QpStatus::Solved);
  QpProblem bad = q.p;
  bad.g[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver->solve(bad, r), QpStatus::NumericalError);
  bad = q.p;
  bad.H(2, 1) = kInf;
  EXPECT_EQ(solver->solve(bad, r), QpStatus::NumericalError);
  // Entries the dual active set's factorisation reads (lower triangle,
  // diagonal) and one it does not (upper triangle): each is found.
  for (const auto& [i, j, v] : {std::tuple{1, 2, kInf}, std::tuple{3, 3, -kInf},
                                std::tuple{5, 0, std::numeric_limits<double>::quiet_NaN()}}) {
    bad = q.p;
    bad.H(i, j) = v;
    EXPECT_EQ(solver->solve(bad, r), QpStatus::NumericalError) << "H(" << i << ", " << j << ")";
  }
  // Non-finite and infeasible at once: the non-finite data is reported.
  bad = q.p;
  bad.H(1, 2) = kInf;
  bad.lb[0] = 1.0;
  bad.ub[0] = -1.0;
  EXPECT_EQ(solver->solve(bad, r), QpStatus::NumericalError);
  bad = q.p;
  bad.A(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver->solve(bad, r), QpStatus::NumericalError);
  bad = q.p;
  bad.ubA[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver->solve(bad, r), QpStatus::NumericalError);
  EXPECT_EQ(solver->solve(q.p, r), QpStatus::Solved);
  EXPECT_LT((r.x - q.x).lpNorm<Eigen::Infinity>(), 1e-6);
}

TEST_P(QpBackendTest, NotSetupAndWrongSizes) {
  std::mt19937 rng(11);
  const KnownQp q = make_known_qp(rng, 6, 4);
  auto solver = make_qp_solver(GetParam());
  QpResult r;
  r.x = Vector::Zero(6);
  r.y = Vector::Zero(10);
  EXPECT_EQ(solver->solve(q.p, r), QpStatus::NotSetup);
  EXPECT_EQ(r.status, QpStatus::NotSetup);
  solver->setup(6, 4, QpSettings{});
  r = solver->make_result();
  const KnownQp other = make_known_qp(rng, 6, 5);
  EXPECT_EQ(solver->solve(other.p, r), QpStatus::NotSetup);  // m differs
  QpResult small;
  small.x = Vector::Zero(5);
  small.y = Vector::Zero(10);
  EXPECT_EQ(solver->solve(q.p, small), QpStatus::NotSetup);  // result not sized
  QpProblem ragged = q.p;
  ragged.lb = Vector::Zero(5);
  EXPECT_EQ(solver->solve(ragged, r), QpStatus::NotSetup);
  EXPECT_EQ(solver->solve(q.p, r), QpStatus::Solved);
  EXPECT_LT((r.x - q.x).lpNorm<Eigen::Infinity>(), 1e-6);
}

TEST_P(QpBackendTest, NoGeneralConstraintsAndInfiniteBounds) {
  // m = 0, all bounds infinite: the unconstrained minimiser -H^{-1} g.
  QpProblem p(4, 0);
  p.H = Matrix::Identity(4, 4) * 2.0;
  p.H(0, 1) = p.H(1, 0) = 0.5;
  p.g << 1, -2, 3, -4;
  auto solver = make_qp_solver(GetParam());
  QpSettings s;
  s.tolerance = 1e-10;
  solver->setup(4, 0, s);
  QpResult r = solver->make_result();
  ASSERT_EQ(solver->solve(p, r), QpStatus::Solved);
  const Vector expect = -Matrix(p.H).ldlt().solve(p.g);
  EXPECT_LT((r.x - expect).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_LT(r.y.lpNorm<Eigen::Infinity>(), 1e-8);
}

TEST_P(QpBackendTest, ResetForcesAColdStartWithTheSameAnswer) {
  const auto seq = drifting_sequence(20, 30, 3, 17);
  auto solver = make_qp_solver(GetParam());
  QpSettings s;
  s.tolerance = 1e-10;
  s.max_iterations = 1000;
  solver->setup(20, 30, s);
  QpResult r1 = solver->make_result(), r2 = solver->make_result();
  ASSERT_EQ(solver->solve(seq[0], r1), QpStatus::Solved);
  ASSERT_EQ(solver->solve(seq[1], r1), QpStatus::Solved);
  solver->reset();
  ASSERT_EQ(solver->solve(seq[1], r2), QpStatus::Solved);
  EXPECT_LT((r1.x - r2.x).lpNorm<Eigen::Infinity>(), 1e-7);
}

INSTANTIATE_TEST_SUITE_P(Backends, QpBackendTest,
                         ::testing::Values(QpBackend::QpOases, QpBackend::ProxSuite,
                                           QpBackend::DualActiveSet),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

TEST(QpSettings, ValidateNamesTheField) {
  QpSettings s;
  EXPECT_NO_THROW(s.validate());
  auto field_of = [](QpSettings bad) {
    try {
      bad.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  s = QpSettings{};
  s.max_iterations = 0;
  EXPECT_NE(field_of(s).find("max_iterations"), std::string::npos);
  s = QpSettings{};
  s.max_time_s = -1;
  EXPECT_NE(field_of(s).find("max_time_s"), std::string::npos);
  s = QpSettings{};
  s.max_time_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(field_of(s).find("max_time_s"), std::string::npos);
  s = QpSettings{};
  s.tolerance = 0;
  EXPECT_NE(field_of(s).find("tolerance"), std::string::npos);
  auto solver = make_qp_solver(QpBackend::QpOases);
  s = QpSettings{};
  s.tolerance = -1;
  EXPECT_THROW(solver->setup(3, 1, s), std::invalid_argument);
}

TEST(QpProblem, SizingAndDefaults) {
  const QpProblem p(7, 3);
  EXPECT_EQ(p.n(), 7);
  EXPECT_EQ(p.m(), 3);
  EXPECT_EQ(p.H.rows(), 7);
  EXPECT_EQ(p.H.cols(), 7);
  EXPECT_EQ(p.A.rows(), 3);
  EXPECT_EQ(p.A.cols(), 7);
  EXPECT_TRUE(p.A.IsRowMajor);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(p.lb[i], -kInf);
    EXPECT_EQ(p.ub[i], kInf);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(p.lbA[i], -kInf);
    EXPECT_EQ(p.ubA[i], kInf);
  }
  auto solver = make_qp_solver(QpBackend::ProxSuite);
  solver->setup(7, 3, QpSettings{});
  const QpResult r = solver->make_result();
  EXPECT_EQ(r.x.size(), 7);
  EXPECT_EQ(r.y.size(), 10);
  EXPECT_EQ(solver->n(), 7);
  EXPECT_EQ(solver->m(), 3);
  EXPECT_EQ(solver->backend(), QpBackend::ProxSuite);
  EXPECT_THROW(QpProblem(0, 1), std::invalid_argument);
}

TEST(QpStrings, EveryEnumHasAName) {
  EXPECT_STREQ(to_string(QpStatus::Solved), "solved");
  EXPECT_STREQ(to_string(QpStatus::MaxIterations), "max_iterations");
  EXPECT_STREQ(to_string(QpStatus::Infeasible), "infeasible");
  EXPECT_STREQ(to_string(QpStatus::NumericalError), "numerical_error");
  EXPECT_STREQ(to_string(QpStatus::NotSetup), "not_setup");
  EXPECT_STREQ(to_string(QpBackend::QpOases), "qpoases");
  EXPECT_STREQ(to_string(QpBackend::ProxSuite), "proxsuite");
}

// --- the dual active-set backend ------------------------------------------------

/// A QP shaped like hmpc's levels (n = N nv, block lower-triangular rows) with
/// the awkward cases a robust solver must handle: velocity- and position-like
/// joint rows (k identical-pattern entries), priority rows that are bands
/// 2e-8 wide, equalities, or all-zero with infinite bounds, duplicated rows
/// and a row repeated with the opposite sign. Feasible by construction (x_ref
/// satisfies everything); g is random, so the optimum is not built in.
QpProblem hmpc_like_qp(std::mt19937& rng, int N, int nv) {
  std::normal_distribution<double> Nd(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int n = N * nv, m = 2 * n + 6 * N;
  QpProblem p(n, m);
  Matrix M = Matrix::NullaryExpr(n, n, [&] { return Nd(rng); });
  p.H = M * M.transpose() / n + 1e-3 * Matrix::Identity(n, n);
  for (int i = 0; i < n; ++i) p.g[i] = 3.0 * Nd(rng);
  const Vector xr = Vector::NullaryExpr(n, [&] { return 0.6 * U(rng) - 0.3; });
  for (int i = 0; i < n; ++i) {
    p.lb[i] = U(rng) < 0.1 ? -kInf : xr[i] - 0.05 - U(rng);
    p.ub[i] = U(rng) < 0.1 ? kInf : xr[i] + 0.05 + U(rng);
  }
  for (int k = 0; k < N; ++k)
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i <= k; ++i) {
        p.A(k * nv + j, i * nv + j) = 0.1;
        p.A(n + k * nv + j, i * nv + j) = 0.01 * (k - i + 1);
      }
  for (int k = 0; k < N; ++k)
    for (int r = 0; r < 6; ++r) {
      const int row = 2 * n + 6 * k + r;
      if (U(rng) < 0.3) continue;  // unused: zero row, infinite bounds
      for (int c = 0; c < (k + 1) * nv; ++c) p.A(row, c) = 0.1 * Nd(rng);
    }
  // A duplicate and an opposite copy of some rows (degenerate working sets).
  for (int t = 0; t < 3; ++t) {
    const int src = 2 * n + static_cast<int>(U(rng) * 6 * N);
    const int dup = 2 * n + static_cast<int>(U(rng) * 6 * N);
    if (src == dup) continue;
    p.A.row(dup) = (t == 2 ? -1.0 : 1.0) * p.A.row(src);
  }
  const Vector Ax = p.A * xr;
  for (int i = 0; i < m; ++i) {
    if (p.A.row(i).lpNorm<Eigen::Infinity>() == 0.0) continue;  // stays +-inf
    if (i < 2 * n) {
      p.lbA[i] = Ax[i] - 0.02 - 0.2 * U(rng);
      p.ubA[i] = Ax[i] + 0.02 + 0.2 * U(rng);
    } else if (U(rng) < 0.15) {
      p.lbA[i] = p.ubA[i] = Ax[i];
    } else {
      const double c = Ax[i] + 1e-8 * (2.0 * U(rng) - 1.0);
      p.lbA[i] = c - 1e-8;
      p.ubA[i] = c + 1e-8;
    }
  }
  return p;
}

/// KKT residuals relative to the data's scale, as the tests below assert them.
void expect_kkt(const QpProblem& p, const QpResult& r, double tol, const std::string& what) {
  const Kkt k = kkt(p, r.x, r.y);
  const double scale = 1.0 + p.g.lpNorm<Eigen::Infinity>() +
                       p.H.lpNorm<Eigen::Infinity>() * r.x.lpNorm<Eigen::Infinity>();
  EXPECT_LT(k.stationarity, tol * scale) << what;
  EXPECT_LT(k.primal, tol) << what;
  EXPECT_LT(k.dual_sign, tol) << what;
  EXPECT_LT(k.complementarity, tol * scale) << what;
}

TEST(DualActiveSet, RandomQpsMeetKktAndAgreeWithQpOases) {
  std::mt19937 rng(424242);
  std::uniform_int_distribution<int> dn(5, 70), dm(0, 140);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = dn(rng), m = dm(rng);
    KnownQp q = make_known_qp(rng, n, m);
    // Off the constructed optimum, with duplicated and opposite rows.
    std::normal_distribution<double> Nd(0.0, 1.0);
    for (int i = 0; i < n; ++i) q.p.g[i] += 0.5 * Nd(rng);
    for (int t = 0; t + 1 < m && t < 4; t += 2) {
      q.p.A.row(t + 1) = (U(rng) < 0.5 ? 1.0 : -1.0) * q.p.A.row(t);
      q.p.lbA[t + 1] = -kInf;
      q.p.ubA[t + 1] = kInf;
      const double ax = q.p.A.row(t + 1).dot(q.x);
      if (U(rng) < 0.5)
        q.p.lbA[t + 1] = ax - 0.1 * U(rng);
      else
        q.p.ubA[t + 1] = ax + 0.1 * U(rng);
    }
    QpSettings s;
    s.max_iterations = 1000;
    s.tolerance = 1e-10;
    auto das = make_qp_solver(QpBackend::DualActiveSet), ref = make_qp_solver(QpBackend::QpOases);
    das->setup(n, m, s);
    ref->setup(n, m, s);
    QpResult rd = das->make_result(), rr = ref->make_result();
    const std::string what =
        "trial " + std::to_string(trial) + " n " + std::to_string(n) + " m " + std::to_string(m);
    ASSERT_EQ(das->solve(q.p, rd), QpStatus::Solved) << what;
    expect_kkt(q.p, rd, 1e-9, what);
    if (ref->solve(q.p, rr) == QpStatus::Solved) {
      ++compared;
      EXPECT_NEAR(rd.objective, rr.objective, 1e-8 * (1.0 + std::abs(rr.objective))) << what;
      EXPECT_LT((rd.x - rr.x).lpNorm<Eigen::Infinity>(), 1e-6) << what;
    }
  }
  EXPECT_GE(compared, 55);
}

TEST(DualActiveSet, HmpcShapedQpsMeetKktAndAgreeWithQpOases) {
  std::mt19937 rng(31337);
  std::uniform_int_distribution<int> dnv(4, 7);
  int compared = 0, trials = 40;
  for (int trial = 0; trial < trials; ++trial) {
    const int N = 10, nv = dnv(rng);
    const QpProblem p = hmpc_like_qp(rng, N, nv);
    QpSettings s;
    s.max_iterations = 1000;
    auto das = make_qp_solver(QpBackend::DualActiveSet), ref = make_qp_solver(QpBackend::QpOases);
    das->setup(p.n(), p.m(), s);
    ref->setup(p.n(), p.m(), s);
    QpResult rd = das->make_result(), rr = ref->make_result();
    const std::string what = "trial " + std::to_string(trial) + " nv " + std::to_string(nv);
    ASSERT_EQ(das->solve(p, rd), QpStatus::Solved) << what;
    expect_kkt(p, rd, 1e-9, what);
    if (ref->solve(p, rr) == QpStatus::Solved) {
      ++compared;
      EXPECT_NEAR(rd.objective, rr.objective, 1e-7 * (1.0 + std::abs(rr.objective))) << what;
    }
  }
  std::printf("hmpc-shaped QPs: qpOASES solved %d of %d\n", compared, trials);
  EXPECT_GE(compared, trials / 2);
}

TEST(DualActiveSet, WarmStartedDriftGivesTheColdAnswers) {
  std::mt19937 rng(2718);
  std::normal_distribution<double> Nd(0.0, 1.0);
  QpProblem p = hmpc_like_qp(rng, 10, 6);
  QpSettings hot_s, cold_s;
  hot_s.max_iterations = cold_s.max_iterations = 1000;
  cold_s.hot_start = false;
  auto hot = make_qp_solver(QpBackend::DualActiveSet),
       cold = make_qp_solver(QpBackend::DualActiveSet);
  hot->setup(p.n(), p.m(), hot_s);
  cold->setup(p.n(), p.m(), cold_s);
  QpResult rh = hot->make_result(), rc = cold->make_result();
  long hot_iters = 0, cold_iters = 0;
  const int steps = 60;
  for (int k = 0; k < steps; ++k) {
    const QpStatus sh = hot->solve(p, rh), sc = cold->solve(p, rc);
    ASSERT_EQ(sc, QpStatus::Solved) << "step " << k;
    ASSERT_EQ(sh, QpStatus::Solved) << "step " << k;
    expect_kkt(p, rh, 1e-9, "step " + std::to_string(k));
    EXPECT_NEAR(rh.objective, rc.objective, 1e-9 * (1.0 + std::abs(rc.objective))) << "step " << k;
    EXPECT_LT((rh.x - rc.x).lpNorm<Eigen::Infinity>(), 1e-7) << "step " << k;
    if (k > 0) {
      hot_iters += rh.iterations;
      cold_iters += rc.iterations;
    }
    // Drift: g moves, and the bands follow a moving feasible point (A dx),
    // as between control steps; the joint rows and the box have the margin.
    for (int i = 0; i < p.n(); ++i) p.g[i] += 0.05 * Nd(rng);
    const Vector dx = Vector::NullaryExpr(p.n(), [&] { return 1e-3 * Nd(rng); });
    const Vector Adx = p.A * dx;
    for (int i = 2 * p.n(); i < p.m(); ++i) {
      if (!std::isfinite(p.lbA[i])) continue;
      p.lbA[i] += Adx[i];
      p.ubA[i] += Adx[i];
    }
  }
  std::printf("[dual_active_set] hmpc-shaped drift, %d steps: hot %ld, cold %ld iterations\n",
              steps - 1, hot_iters, cold_iters);
  EXPECT_LT(hot_iters * 3, cold_iters);
}

/// Two warm dual active-set solvers of one size, one told the update hint
/// (QpProblem::unchanged_rows) and one never: solve_alike() solves a problem
/// with both and expects the same answer bit for bit.
struct HintedAndPlain {
  HintedAndPlain(int n, int m) {
    qs.max_iterations = 1000;
    hinted->setup(n, m, qs);
    plain->setup(n, m, qs);
    rh = hinted->make_result();
    rp = plain->make_result();
  }
  /// p solved by both, the hinted solver told `hint` unchanged rows: both
  /// Solved, x, y and the iteration count equal.
  void solve_alike(const QpProblem& p, int hint) {
    QpProblem ph = p, pp = p;
    ph.unchanged_rows = hint;
    pp.unchanged_rows = 0;
    const QpStatus sh = hinted->solve(ph, rh), sp = plain->solve(pp, rp);
    ASSERT_EQ(sp, QpStatus::Solved);
    ASSERT_EQ(sh, sp);
    EXPECT_EQ(rh.x, rp.x);
    EXPECT_EQ(rh.y, rp.y);
    EXPECT_EQ(rh.iterations, rp.iterations);
  }
  QpSettings qs;
  std::unique_ptr<QpSolver> hinted = make_qp_solver(QpBackend::DualActiveSet),
                            plain = make_qp_solver(QpBackend::DualActiveSet);
  QpResult rh, rp;
};

// QpProblem::unchanged_rows: with the joint rows promised unchanged and the
// priority rows rewritten every step (new values, rows switched between
// zero and nonzero), the hinted solver gives the unhinted one's answers bit
// for bit, also across a reset(); a NaN in a rewritten row is still found.
TEST(DualActiveSet, UnchangedRowsHintGivesTheSameAnswersBitForBit) {
  std::mt19937 rng(1618);
  std::normal_distribution<double> Nd(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int N = 10, nv = 6;
  QpProblem p = hmpc_like_qp(rng, N, nv);
  const int n = p.n(), m = p.m(), joint = 2 * n;
  HintedAndPlain pair(n, m);
  auto &hinted = pair.hinted, &plain = pair.plain;
  QpResult &rh = pair.rh, &rp = pair.rp;
  for (int k = 0; k < 40; ++k) {
    SCOPED_TRACE("step " + std::to_string(k));
    if (k == 25) {  // both cold: reset() also drops the warm start
      hinted->reset();
      plain->reset();
    }
    ASSERT_NO_FATAL_FAILURE(pair.solve_alike(p, k == 0 ? 0 : joint));
    // Next step: g drifts, every priority row is rewritten (some become zero
    // rows with infinite bounds, some zero rows come back), bands around 0.
    for (int i = 0; i < n; ++i) p.g[i] += 0.05 * Nd(rng);
    for (int i = joint; i < m; ++i) {
      if (U(rng) < 0.2) {
        p.A.row(i).setZero();
        p.lbA[i] = -kInf;
        p.ubA[i] = kInf;
        continue;
      }
      const int k_step = (i - joint) / 6;
      p.A.row(i).setZero();
      for (int c = 0; c < (k_step + 1) * nv; ++c) p.A(i, c) = 0.1 * Nd(rng);
      // Around the last answer, which meets the (unchanged) box and joint
      // rows: the next problem stays feasible.
      const double c = p.A.row(i).dot(rp.x);
      p.lbA[i] = c - 1e-3 - 0.01 * U(rng);
      p.ubA[i] = c + 1e-3 + 0.01 * U(rng);
    }
  }
  // A NaN in a row outside the promise is found; one inside it would not be
  // looked for (the caller's promise), so the test only covers the former.
  QpProblem bad = p;
  bad.unchanged_rows = joint;
  bad.A(m - 1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(hinted->solve(bad, rh), QpStatus::NumericalError);
  // And the solver recovers on the next problem, hint and all.
  QpProblem ph = p;
  ph.unchanged_rows = joint;
  ASSERT_EQ(plain->solve(p, rp), QpStatus::Solved);
  ASSERT_EQ(hinted->solve(ph, rh), QpStatus::Solved);
  EXPECT_LT((rh.x - rp.x).lpNorm<Eigen::Infinity>(), 1e-7);
}

// The dual active set reads A's leading run of sparse rows (at most n/4
// nonzeros each: hmpc's joint rows) from a copy. A sequence in which rows of
// that run are filled (the run ends there), emptied and restored, each
// step's problem the last one with one row changed, is solved by a warm
// solver told the true unchanged-rows hint and by one told none. Both answer
// bit for bit alike (the hint changes no arithmetic); the answer meets the
// KKT conditions of the problem as it is now and equals a fresh solver's.
// A filled row is an equality the last answer misses, so the answer must
// move: a solver reading the old copy would answer the previous problem.
TEST(DualActiveSet, SparseRowsCopyFollowsRowsThatChangeDensity) {
  std::mt19937 rng(2718);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int N = 10, nv = 6;
  const QpProblem base = hmpc_like_qp(rng, N, nv);
  const int n = base.n(), m = base.m(), joint = 2 * n;
  HintedAndPlain pair(n, m);
  const QpResult &rh = pair.rh, &rp = pair.rp;
  ASSERT_NO_FATAL_FAILURE(pair.solve_alike(base, 0));
  enum class Change { Fill, Empty, Restore, None };
  struct Step {
    const char* what;
    Change change;
    int row;   // the row changed
    int hint;  // the true unchanged_rows: rows [0, hint) as at the last solve
  };
  QpProblem p = base;
  for (const Step st : {Step{"row 0 filled", Change::Fill, 0, 0},
                        Step{"the same, every row hinted", Change::None, 0, m},
                        Step{"row 0 restored", Change::Restore, 0, 0},
                        Step{"last joint row filled", Change::Fill, joint - 1, joint - 1},
                        Step{"row 3 emptied", Change::Empty, 3, 3},
                        Step{"the same, every row hinted", Change::None, 0, m},
                        Step{"row 3 restored", Change::Restore, 3, 3}}) {
    SCOPED_TRACE(st.what);
    const Vector x_last = rp.x;
    const int r = st.row;
    switch (st.change) {
      case Change::Fill:
        // Every entry nonzero, an equality 0.01 (1 + |a|) off the last answer.
        for (int j = 0; j < n; ++j) p.A(r, j) = 0.01 * (1.0 + U(rng));
        p.lbA[r] = p.ubA[r] = p.A.row(r).dot(x_last) + 0.01 * (1.0 + p.A.row(r).norm());
        break;
      case Change::Empty:
        p.A.row(r).setZero();
        p.lbA[r] = -kInf;
        p.ubA[r] = kInf;
        break;
      case Change::Restore:
        p.A.row(r) = base.A.row(r);
        p.lbA[r] = base.lbA[r];
        p.ubA[r] = base.ubA[r];
        break;
      case Change::None:
        break;
    }
    ASSERT_NO_FATAL_FAILURE(pair.solve_alike(p, st.hint));
    expect_kkt(p, rh, 1e-9, st.what);
    auto fresh = make_qp_solver(QpBackend::DualActiveSet);
    fresh->setup(n, m, pair.qs);
    QpResult rf = fresh->make_result();
    ASSERT_EQ(fresh->solve(p, rf), QpStatus::Solved);
    EXPECT_LT((rh.x - rf.x).lpNorm<Eigen::Infinity>(), 1e-7);
    if (st.change == Change::Fill) {
      EXPECT_GT((rh.x - x_last).lpNorm<Eigen::Infinity>(), 1e-4) << "the answer did not move";
      EXPECT_NEAR(p.A.row(r).dot(rh.x), p.lbA[r], 1e-9);
    }
  }
}

// QpSolver::set_deadline: a deadline already passed stops the dual active
// set at its first working-set change with MaxIterations and a finite last
// iterate; lifted again (time_point::max()), the same QP is solved.
TEST(DualActiveSet, APassedDeadlineStopsTheSolve) {
  std::mt19937 rng(99);
  int stopped = 0;
  for (int trial = 0; trial < 20; ++trial) {
    KnownQp q = make_known_qp(rng, 30, 60);
    if (q.active < 2) continue;  // it must need working-set changes
    QpSettings s;
    s.max_iterations = 1000;
    auto das = make_qp_solver(QpBackend::DualActiveSet);
    das->setup(30, 60, s);
    QpResult r = das->make_result();
    das->set_deadline(std::chrono::steady_clock::now() - std::chrono::seconds(1));
    EXPECT_EQ(das->solve(q.p, r), QpStatus::MaxIterations) << trial;
    EXPECT_TRUE(r.x.allFinite()) << trial;
    das->reset();
    das->set_deadline(std::chrono::steady_clock::time_point::max());
    ASSERT_EQ(das->solve(q.p, r), QpStatus::Solved) << trial;
    EXPECT_LT((r.x - q.x).lpNorm<Eigen::Infinity>(), 1e-6) << trial;
    ++stopped;
  }
  EXPECT_GE(stopped, 10);
}

TEST(DualActiveSet, ParallelAndEqualityConflictsAreInfeasible) {
  auto solver = make_qp_solver(QpBackend::DualActiveSet);
  solver->setup(3, 2, QpSettings{});
  QpResult r = solver->make_result();
  QpProblem p(3, 2);
  p.H.setIdentity();
  p.g << 1, 2, 3;
  // x0 + x1 >= 1 and x0 + x1 <= 0: parallel rows, no bounds.
  p.A << 1, 1, 0, 1, 1, 0;
  p.lbA << 1, -kInf;
  p.ubA << kInf, 0;
  EXPECT_EQ(solver->solve(p, r), QpStatus::Infeasible);
  // Two inconsistent equalities on dependent rows.
  p.A << 1, 0, 1, 2, 0, 2;
  p.lbA << 1, 3;
  p.ubA << 1, 3;
  EXPECT_EQ(solver->solve(p, r), QpStatus::Infeasible);
  // Consistent duplicates are fine.
  p.lbA << 1, 2;
  p.ubA << 1, 2;
  ASSERT_EQ(solver->solve(p, r), QpStatus::Solved);
  expect_kkt(p, r, 1e-9, "duplicate equality");
  // An all-zero row whose bounds exclude 0.
  p.A.row(1).setZero();
  p.lbA[1] = 0.5;
  p.ubA[1] = kInf;
  EXPECT_EQ(solver->solve(p, r), QpStatus::Infeasible);
  // A box conflicting with a row.
  p.A.row(1) << 0, 1, 0;
  p.lbA[1] = 2;
  p.ub.setConstant(1);
  EXPECT_EQ(solver->solve(p, r), QpStatus::Infeasible);
}

TEST(DualActiveSet, IndefiniteHessianIsNumericalError) {
  auto solver = make_qp_solver(QpBackend::DualActiveSet);
  solver->setup(2, 0, QpSettings{});
  QpResult r = solver->make_result();
  QpProblem p(2, 0);
  p.H << 1, 2, 2, 1;  // eigenvalues 3, -1
  p.g << 1, 1;
  EXPECT_EQ(solver->solve(p, r), QpStatus::NumericalError);
  p.H << 1, 0, 0, 0;  // singular
  EXPECT_EQ(solver->solve(p, r), QpStatus::NumericalError);
  p.H << 2, 0, 0, 1;
  EXPECT_EQ(solver->solve(p, r), QpStatus::Solved);
  EXPECT_NEAR(r.x[0], -0.5, 1e-12);
  EXPECT_NEAR(r.x[1], -1.0, 1e-12);
}

// The backend's Cholesky (hmpc/math/dense_kernels.hpp, the build the CPU
// runs): every size 1..13 (each remainder of the blocking) and 60, unconstrained, against Eigen's
// LLT to 1e-10; a matrix whose only negative pivot is the last one is NumericalError.
TEST(DualActiveSet, CholeskyOfEverySizeMatchesEigen) {
  std::mt19937 rng(7);
  std::normal_distribution<double> Nd(0.0, 1.0);
  for (int n : {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 60}) {
    QpProblem p(n, 0);
    const Matrix M = Matrix::NullaryExpr(n, n, [&] { return Nd(rng); });
    p.H = M * M.transpose() + 0.1 * Matrix::Identity(n, n);
    p.g = Vector::NullaryExpr(n, [&] { return Nd(rng); });
    auto solver = make_qp_solver(QpBackend::DualActiveSet);
    solver->setup(n, 0, QpSettings{});
    QpResult r = solver->make_result();
    ASSERT_EQ(solver->solve(p, r), QpStatus::Solved) << "n = " << n;
    const Vector x = -p.H.llt().solve(p.g);
    EXPECT_LE((r.x - x).lpNorm<Eigen::Infinity>(), 1e-10 * (1.0 + x.lpNorm<Eigen::Infinity>()))
        << "n = " << n;
    // Make the last leading minor negative: H - (d + 1) e_n e_n' with d the
    // Schur complement of the last pivot.
    const Eigen::LLT<Matrix> llt(p.H);
    const double d = llt.matrixL()(n - 1, n - 1) * llt.matrixL()(n - 1, n - 1);
    p.H(n - 1, n - 1) -= d + 1.0;
    EXPECT_EQ(solver->solve(p, r), QpStatus::NumericalError) << "n = " << n;
  }
}

TEST(DualActiveSet, SolveAllocatesNothingAfterSetup) {
  std::mt19937 rng(99);
  QpProblem p = hmpc_like_qp(rng, 10, 6);
  const KnownQp small = make_known_qp(rng, 30, 40);
  std::normal_distribution<double> Nd(0.0, 1.0);
  QpSettings s;
  s.max_iterations = 1000;
  auto solver = make_qp_solver(QpBackend::DualActiveSet);
  solver->setup(p.n(), p.m(), s);
  QpResult r = solver->make_result();
  QpSettings cap;
  cap.max_iterations = 1;
  auto capped = make_qp_solver(QpBackend::DualActiveSet);
  capped->setup(30, 40, cap);
  QpResult rc = capped->make_result();
  QpProblem bad = p;
  bad.g[0] = std::numeric_limits<double>::quiet_NaN();
  int solved = 0;
  const long allocs = hmpc::testing::count_allocations([&] {
    for (int k = 0; k < 20; ++k) {
      solved += solver->solve(p, r) == QpStatus::Solved;  // cold, then hot
      for (int i = 0; i < p.n(); ++i) p.g[i] += 0.05 * Nd(rng);
    }
    solver->reset();
    solved += solver->solve(p, r) == QpStatus::Solved;
    EXPECT_EQ(solver->solve(bad, r), QpStatus::NumericalError);
    EXPECT_EQ(capped->solve(small.p, rc), QpStatus::MaxIterations);
  });
  EXPECT_EQ(solved, 21);
  EXPECT_EQ(allocs, 0);
}

TEST(QpStrings, BackendFromString) {
  for (QpBackend b : {QpBackend::QpOases, QpBackend::ProxSuite, QpBackend::DualActiveSet})
    EXPECT_EQ(qp_backend_from_string(to_string(b)), b);
  EXPECT_STREQ(to_string(QpBackend::DualActiveSet), "dual_active_set");
  EXPECT_THROW(qp_backend_from_string("daqp"), std::invalid_argument);
  EXPECT_THROW(qp_backend_from_string(""), std::invalid_argument);
  auto s = make_qp_solver(QpBackend::DualActiveSet);
  EXPECT_EQ(s->backend(), QpBackend::DualActiveSet);
}

}  // namespace
}  // namespace hmpc
