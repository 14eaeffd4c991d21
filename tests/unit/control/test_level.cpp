// One level's QP data: the fixed-model fast build against the general one,
// the acceleration-change penalty and the error saturation against their
// definitions.
#include <gtest/gtest.h>

#include <random>

#include "control/level_qp.hpp"
#include "hmpc/robot/kinematics.hpp"

using namespace hmpc;

namespace {
/// A spiral whose priorities switch at t = 0.05 s, inside the first horizon
/// (so the weights differ along it: the fast path must handle runs).
TaskSpec two_phase_task() {
  TaskSpec t;
  t.name = "two_phase";
  SpiralSpec sp;
  sp.radius = 0.05;
  sp.pitch = 0.02;
  sp.turns = 1;
  sp.duration = 1.0;
  t.path = make_spiral_trajectory(sp);
  TaskPhase a, b;
  a.name = "a";
  a.t_begin = 0.0;
  a.t_end = a.t_motion_end = 0.05;
  b.name = "b";
  b.t_begin = 0.05;
  b.t_end = b.t_motion_end = 1.0;
  b.priorities.high = {true, true, true, true, false, false};
  b.priorities.low = {false, false, false, false, true, true};
  t.phases = {a, b};
  return t;
}

double rel_diff(const Matrix& a, const Matrix& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
}

const QpSolverFactory kQp = [] { return make_qp_solver(QpBackend::QpOases); };

/// A random state (q0 near home, v0, the previous acceleration) and a model
/// sequence J_k, Jdot_k: all equal to the state's (fixed) or along a random
/// joint trajectory from it.
struct RandomSequence {
  Vector q0, v0, a_prev;
  KinematicsData kin;
  std::vector<Matrix6x> J, Jdot;
};
RandomSequence random_sequence(const RobotModel& model, int N, bool fixed, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const int nv = model.nv();
  RandomSequence r{model.home(), Vector(nv), Vector(nv), KinematicsData(model), {}, {}};
  for (int j = 0; j < nv; ++j) {
    r.q0[j] += 0.3 * u(rng);
    r.v0[j] = 0.5 * u(rng);
    r.a_prev[j] = 0.3 * u(rng);
  }
  compute_kinematics(model, r.kin, r.q0, r.v0);
  r.J.assign(N, r.kin.J);
  r.Jdot.assign(N, r.kin.Jdot);
  KinematicsData kk(model);
  for (int k = 1; k < N && !fixed; ++k) {
    Vector qk = r.q0, vk = r.v0;
    for (int j = 0; j < nv; ++j) {
      qk[j] += 0.05 * k * u(rng);
      vk[j] += 0.1 * u(rng);
    }
    compute_kinematics(model, kk, qk, vk);
    r.J[k] = kk.J;
    r.Jdot[k] = kk.Jdot;
  }
  return r;
}
/// The sequence's model and previous acceleration into a level.
void load(detail::LevelQp& l, const RandomSequence& r) {
  for (int k = 0; k < l.N(); ++k) {
    l.J(k) = r.J[k];
    l.Jdot(k) = r.Jdot[k];
  }
  l.set_previous_acceleration(r.a_prev);
}
}  // namespace

class LevelQpTest : public ::testing::TestWithParam<std::string> {};

// The structured builds give the reference (rank-update) build's H, g, A and
// bounds to rounding, for every role, with a terminal weight and a phase
// switch inside the horizon: all J_k equal (Toeplitz path) and J_k along a
// random joint trajectory (own rank-update kernel).
void check_structured_build(const std::string& robot, bool fixed_model) {
  const RobotModel model = RobotModel::from_file(robot);
  const int nv = model.nv();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const double terminal : {1.0, 5.0})
    for (const auto role :
         {detail::LevelRole::High, detail::LevelRole::Low, detail::LevelRole::Weighted})
      for (const int N : {1, 2, 10}) {
        ControllerSettings s;
        s.terminal_weight = terminal;
        s.regularisation_jerk_time = 0.01;
        const bool priority = role == detail::LevelRole::Low;
        detail::LevelQp fast(model, s, N, role, priority, kQp);
        detail::LevelQp general(model, s, N, role, priority, kQp);
        fast.set_structured_build(true, true);
        general.set_structured_build(false, false);
        const RandomSequence rs = random_sequence(model, N, fixed_model, rng);
        const TaskReference ref(two_phase_task(), rs.kin.p, rs.kin.R);
        for (detail::LevelQp* l : {&fast, &general}) {
          load(*l, rs);
          const Vector lb = -0.5 * model.limits().a_max, ub = model.limits().a_max;
          l->build(0.0, rs.q0, rs.v0, rs.kin.p, rs.kin.R, ref, lb, ub);
        }
        ASSERT_EQ(fast.last_build_was_fixed(), fixed_model && N > 1);
        ASSERT_FALSE(general.last_build_was_fixed());
        const QpProblem &f = fast.problem(), &g = general.problem();
        EXPECT_LT(rel_diff(f.H, g.H), 1e-12) << "N " << N << " role " << int(role);
        EXPECT_LT(rel_diff(f.g, g.g), 1e-12);
        EXPECT_LT(rel_diff(f.A, g.A), 1e-12);
        EXPECT_EQ(f.lb, g.lb);
        EXPECT_EQ(f.ub, g.ub);
        EXPECT_LT(rel_diff(f.lbA.head(2 * N * nv), g.lbA.head(2 * N * nv)), 1e-12);
        EXPECT_LT(rel_diff(f.ubA.head(2 * N * nv), g.ubA.head(2 * N * nv)), 1e-12);
        EXPECT_TRUE((f.H - f.H.transpose()).cwiseAbs().maxCoeff() <= 0.0) << "H symmetric";
        // The priority rows' data (pose errors of an input sequence).
        if (priority) {
          Vector a(N * nv), ef(6 * N), eg(6 * N);
          for (int i = 0; i < a.size(); ++i) a[i] = u(rng);
          fast.pose_errors(a, ef);
          general.pose_errors(a, eg);
          EXPECT_LT(rel_diff(ef, eg), 1e-12);
        }
      }
}

TEST_P(LevelQpTest, FixedModelFastPathMatchesTheGeneralBuild) {
  check_structured_build(GetParam(), true);
}

TEST_P(LevelQpTest, TimeVaryingStructuredBuildMatchesTheGeneralBuild) {
  check_structured_build(GetParam(), false);
}

// hmpc's low level built on its refinement (LevelQp::build_on: H_base +
// G'W_add G) is the low level built alone, to rounding, along a random
// time-varying model with a phase switch and a terminal weight inside the
// horizon; and where the rows do not nest (the low level without the
// high-priority cost) it falls back to the full build: the same numbers.
TEST_P(LevelQpTest, LowLevelBuiltOnTheRefinementMatchesItsOwnBuild) {
  const RobotModel model = RobotModel::from_file(GetParam());
  const int nv = model.nv();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const bool keeps_high : {true, false})
    for (const int N : {1, 3, 10}) {
      SCOPED_TRACE("N " + std::to_string(N) + (keeps_high ? " nested" : " not nested"));
      ControllerSettings s;
      s.terminal_weight = 4.0;
      s.low_level_keeps_high_cost = keeps_high;
      detail::LevelQp refine(model, s, N, detail::LevelRole::High, false, kQp);
      detail::LevelQp alone(model, s, N, detail::LevelRole::Low, true, kQp);
      detail::LevelQp on(model, s, N, detail::LevelRole::Low, true, kQp);
      const RandomSequence rs = random_sequence(model, N, false, rng);
      const Vector &q0 = rs.q0, &v0 = rs.v0;
      // A reference 5 cm off (so the saturation acts on some steps).
      const TaskReference ref(two_phase_task(), rs.kin.p + Vector3(0.05, -0.02, 0.01), rs.kin.R);
      const Vector lb = -0.5 * model.limits().a_max, ub = model.limits().a_max;
      for (detail::LevelQp* l : {&refine, &alone, &on}) load(*l, rs);
      refine.build(0.0, q0, v0, rs.kin.p, rs.kin.R, ref, lb, ub);
      alone.build(0.0, q0, v0, rs.kin.p, rs.kin.R, ref, lb, ub);
      on.build_on(refine, 0.0, q0, v0, rs.kin.R, ref, lb, ub);
      const QpProblem &a = alone.problem(), &b = on.problem();
      EXPECT_LT(rel_diff(b.H, a.H), 1e-12);
      EXPECT_LT(rel_diff(b.g, a.g), 1e-12);
      EXPECT_TRUE((b.H - b.H.transpose()).cwiseAbs().maxCoeff() <= 0.0) << "H symmetric";
      EXPECT_EQ(b.A, a.A);
      EXPECT_EQ(b.lb, a.lb);
      EXPECT_EQ(b.ub, a.ub);
      EXPECT_EQ(b.lbA, a.lbA);
      EXPECT_EQ(b.ubA, a.ubA);
      // Same prediction and targets: the priority rows' data agree too.
      Vector x(N * nv), ea(6 * N), eb(6 * N);
      for (int i = 0; i < x.size(); ++i) x[i] = u(rng);
      alone.pose_errors(x, ea);
      on.pose_errors(x, eb);
      EXPECT_EQ(ea, eb);
      // Rows that do not nest: build_on is the full build, bit for bit.
      if (!keeps_high) {
        EXPECT_EQ(b.H, a.H);
        EXPECT_EQ(b.g, a.g);
      }
    }
}

// The acceleration-change penalty: the QP's quadratic form of a level with
// regularisation_jerk_time = tau minus that of the same level without it is
// 1/2 sum_k R_j (a_k - a_{k-1})^2 (a_{-1} = the previous acceleration), with
// R_j = (tau / (a_max dt))^2, up to a constant.
TEST_P(LevelQpTest, AccelerationChangePenaltyIsTheSumOfSquaredChanges) {
  const RobotModel model = RobotModel::from_file(GetParam());
  const int nv = model.nv(), N = 10;
  ControllerSettings s0, s1;
  s0.regularisation_jerk_time = 0.0;
  s1.regularisation_jerk_time = 0.02;
  detail::LevelQp l0(model, s0, N, detail::LevelRole::High, false, kQp);
  detail::LevelQp l1(model, s1, N, detail::LevelRole::High, false, kQp);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  Vector q0 = model.home(), v0 = Vector::Zero(nv), ap(nv);
  for (int j = 0; j < nv; ++j) ap[j] = u(rng);
  KinematicsData kin(model);
  compute_kinematics(model, kin, q0, v0);
  const TaskReference ref(two_phase_task(), kin.p, kin.R);
  for (detail::LevelQp* l : {&l0, &l1}) {
    for (int k = 0; k < N; ++k) {
      l->J(k) = kin.J;
      l->Jdot(k) = kin.Jdot;
    }
    l->set_previous_acceleration(ap);
    l->build(0.0, q0, v0, kin.p, kin.R, ref, -model.limits().a_max, model.limits().a_max);
  }
  auto qp_cost = [](const QpProblem& p, const Vector& a) {
    return 0.5 * a.dot(p.H * a) + p.g.dot(a);
  };
  auto penalty = [&](const Vector& a) {
    double c = 0;
    for (int k = 0; k < N; ++k)
      for (int j = 0; j < nv; ++j) {
        const double prev = k == 0 ? ap[j] : a[(k - 1) * nv + j];
        const double rj =
            std::pow(s1.regularisation_jerk_time / (model.limits().a_max[j] * s1.dt), 2);
        c += 0.5 * rj * std::pow(a[k * nv + j] - prev, 2);
      }
    return c;
  };
  const Vector zero = Vector::Zero(N * nv);
  const double c0 = qp_cost(l1.problem(), zero) - qp_cost(l0.problem(), zero) - penalty(zero);
  for (int trial = 0; trial < 5; ++trial) {
    Vector a(N * nv);
    for (int i = 0; i < a.size(); ++i) a[i] = u(rng);
    const double lhs = qp_cost(l1.problem(), a) - qp_cost(l0.problem(), a);
    EXPECT_NEAR(lhs, penalty(a) + c0, 1e-9 * std::max(1.0, penalty(a)));
  }
}

// With N = 1 (hqp) the acceleration-change penalty is left out: the same H
// and g as without it.
TEST_P(LevelQpTest, AccelerationChangePenaltyIsOffForAOneStepHorizon) {
  const RobotModel model = RobotModel::from_file(GetParam());
  const int nv = model.nv();
  ControllerSettings s0, s1;
  s0.regularisation_jerk_time = 0.0;
  s1.regularisation_jerk_time = 0.05;
  detail::LevelQp l0(model, s0, 1, detail::LevelRole::High, false, kQp);
  detail::LevelQp l1(model, s1, 1, detail::LevelRole::High, false, kQp);
  KinematicsData kin(model);
  compute_kinematics(model, kin, model.home(), Vector::Zero(nv));
  const TaskReference ref(two_phase_task(), kin.p, kin.R);
  for (detail::LevelQp* l : {&l0, &l1}) {
    l->J(0) = kin.J;
    l->Jdot(0) = kin.Jdot;
    l->set_previous_acceleration(Vector::Constant(nv, 0.3));
    l->build(0.0, model.home(), Vector::Zero(nv), kin.p, kin.R, ref, -model.limits().a_max,
             model.limits().a_max);
  }
  EXPECT_EQ(l0.problem().H, l1.problem().H);
  EXPECT_EQ(l0.problem().g, l1.problem().g);
}

namespace {
/// Weighted norms of the position and orientation parts of step k's error.
std::pair<double, double> weighted_norms(const Vector& e, int k, const ControllerSettings& s) {
  return {e.segment<3>(6 * k).norm() / s.position_tolerance,
          e.segment<3>(6 * k + 3).norm() / s.orientation_tolerance};
}
}  // namespace

// Error saturation: the free-response pose error (pose_errors of a = 0) of
// every step is the unsaturated one shortened to error_saturation
// tolerances, direction kept, both for position and orientation; inside the
// band nothing changes; H does not depend on it (targets move, weights do
// not); and the high, low and refinement roles see the same saturated error
// (hmpc's priority rows compare them).
TEST_P(LevelQpTest, ErrorSaturationShortensTheFreeResponseErrorOnly) {
  const RobotModel model = RobotModel::from_file(GetParam());
  const int nv = model.nv(), N = 10;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  Vector q0 = model.home(), v0(nv);
  for (int j = 0; j < nv; ++j) v0[j] = 0.2 * u(rng);
  KinematicsData kin(model);
  compute_kinematics(model, kin, q0, v0);
  // Reference 0.3 m / 0.3 rad away with a band of 3 tolerances (saturated),
  // and a band wider than every error (1e5 tolerances: nothing changes).
  for (const double c : {3.0, 1e5}) {
    SCOPED_TRACE(c);
    const double offset = 0.3;
    const Vector3 p_start = kin.p + offset * Vector3(0.6, -0.48, 0.64);
    const Matrix3 R_start = exp3(Vector3(-0.8, 0.0, 0.6) * offset) * kin.R;
    const TaskReference ref(two_phase_task(), p_start, R_start);
    ControllerSettings off, on;
    off.error_saturation = 0.0;
    on.error_saturation = c;
    const auto roles = {detail::LevelRole::High, detail::LevelRole::Low};
    std::vector<Vector> errs;
    for (const auto role : roles)
      for (const ControllerSettings* st : {&off, &on}) {
        detail::LevelQp l(model, *st, N, role, false, kQp);
        for (int k = 0; k < N; ++k) {
          l.J(k) = kin.J;
          l.Jdot(k) = kin.Jdot;
        }
        l.build(0.0, q0, v0, kin.p, kin.R, ref, -model.limits().a_max, model.limits().a_max);
        Vector e(6 * N);
        l.pose_errors(Vector::Zero(N * nv), e);
        errs.push_back(e);
        if (st == &off) {
          detail::LevelQp l_on(model, on, N, role, false, kQp);
          for (int k = 0; k < N; ++k) {
            l_on.J(k) = kin.J;
            l_on.Jdot(k) = kin.Jdot;
          }
          l_on.build(0.0, q0, v0, kin.p, kin.R, ref, -model.limits().a_max, model.limits().a_max);
          EXPECT_EQ(l.problem().H, l_on.problem().H) << "weights unchanged";
          if (c > 1e4) {
            EXPECT_EQ(l.problem().g, l_on.problem().g) << "inside the band";
          }
        }
      }
    // errs: [high off, high on, low off, low on]
    EXPECT_LT((errs[1] - errs[3]).norm(), 1e-15 * (1 + errs[1].norm())) << "same in every role";
    for (int k = 0; k < N; ++k) {
      const auto [p_off, o_off] = weighted_norms(errs[0], k, on);
      const auto [p_on, o_on] = weighted_norms(errs[1], k, on);
      EXPECT_NEAR(p_on, std::min(p_off, c), 1e-9 * p_off) << "step " << k;
      EXPECT_NEAR(o_on, std::min(o_off, c), 1e-9 * o_off) << "step " << k;
      for (int b = 0; b < 2; ++b) {  // direction kept
        const Vector3 d_off = errs[0].segment<3>(6 * k + 3 * b),
                      d_on = errs[1].segment<3>(6 * k + 3 * b);
        EXPECT_LT(d_off.normalized().cross(d_on.normalized()).norm(), 1e-9);
        EXPECT_GT(d_off.dot(d_on), 0.0);
      }
      if (c < 10) {  // the saturation did act
        EXPECT_GT(p_off, 10.0);
        EXPECT_GT(o_off, 10.0);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, LevelQpTest,
                         ::testing::Values("robots/B.yaml", "robots/D.yaml", "robots/ur5.yaml"));
