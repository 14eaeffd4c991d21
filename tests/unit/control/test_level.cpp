// One level's QP data: the structured builds (fixed model, own kernel, and
// the low level on its refinement) against the dense definition
// H = G' W G + H_reg, the acceleration-change penalty and the error
// saturation against their definitions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/cost.hpp"
#include "control/level.hpp"
#include "hmpc/io/robot_file.hpp"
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
/// near_limit: the first joint starts 2 % of its range below its upper
/// limit and the last 3 % above its lower one (inside the limit-margin band).
RandomSequence random_sequence(const RobotModel& model, int N, bool fixed, std::mt19937& rng,
                               bool near_limit = false) {
  std::uniform_real_distribution<double> u(-1, 1);
  const int nv = model.nv();
  RandomSequence r{model.home(), Vector(nv), Vector(nv), KinematicsData(model), {}, {}};
  for (int j = 0; j < nv; ++j) {
    r.q0[j] += 0.3 * u(rng);
    r.v0[j] = 0.5 * u(rng);
    r.a_prev[j] = 0.3 * u(rng);
  }
  if (near_limit) {
    const JointLimits& L = model.limits();
    r.q0[0] = L.q_max[0] - 0.02 * (L.q_max[0] - L.q_min[0]);
    r.q0[nv - 1] = L.q_min[nv - 1] + 0.03 * (L.q_max[nv - 1] - L.q_min[nv - 1]);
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
/// The sequence's model into a horizon, its prediction built from the state.
void load(detail::Horizon& h, const RandomSequence& r, double dt) {
  for (int k = 0; k < h.N; ++k) {
    h.J[k] = r.J[k];
    h.Jdot[k] = r.Jdot[k];
  }
  detail::build_prediction(h, dt, r.v0, r.kin.p);
}

/// A horizon with the model fixed at kin's along it, built from (v0, kin.p).
detail::Horizon fixed_horizon(int N, const KinematicsData& kin, const Vector& v0, double dt) {
  detail::Horizon h(N, static_cast<int>(v0.size()), true);
  for (int k = 0; k < N; ++k) {
    h.J[k] = kin.J;
    h.Jdot[k] = kin.Jdot;
  }
  detail::build_prediction(h, dt, v0, kin.p);
  return h;
}

/// The QP cost of a level by its definition, densely from G and Sq:
///   H = G' W G + H_reg + Sp' M Sp,
///   g = G' W (y0 - yref) + Sv' R_v v_free - [R_j a_prev; 0] + Sp' M (p_free - edge),
/// with the look-ahead position p = q + T v (T = the level's per-joint
/// look-ahead, s): p_free = q_free + T v_free, Sp = Sq + T Sv; M = wm min(1,
/// d / ramp) on the rows (k, i) whose p_free lies d deep in the
/// limit-margin band (0 elsewhere), edge the band's edge there.
std::pair<Matrix, Vector> dense_cost(const detail::LevelModel& m, const detail::LevelData& d,
                                     const detail::Horizon& h, const Vector& a_prev) {
  const Matrix G = h.G;
  Matrix H = G.transpose() * d.w.asDiagonal() * G + Matrix(m.H_reg);
  Vector g = G.transpose() * d.w.asDiagonal() * (h.y0 - d.yref);
  Vector rv(m.n);
  for (int k = 0; k < m.N; ++k) rv.segment(k * m.nv, m.nv) = m.rv;
  g += m.Sv.transpose() * rv.cwiseProduct(d.v_free);
  g.head(m.nv) -= m.rj.cwiseProduct(a_prev);
  Vector T(m.n);
  for (int r = 0; r < m.n; ++r) T[r] = m.lookahead[r % m.nv];
  const Vector p_free = d.q_free + T.cwiseProduct(d.v_free);
  const Matrix Sp = m.Sq + T.asDiagonal() * m.Sv;
  Vector M = Vector::Zero(m.n), edge = p_free;
  for (int r = 0; r < m.n; ++r) {
    const int i = r % m.nv;
    if (p_free[r] < m.band_lo[i]) edge[r] = m.band_lo[i];
    if (p_free[r] > m.band_hi[i]) edge[r] = m.band_hi[i];
    M[r] = m.wm * std::min(1.0, std::abs(p_free[r] - edge[r]) / m.band_ramp[i]);
  }
  H += Sp.transpose() * M.asDiagonal() * Sp;
  g += Sp.transpose() * M.cwiseProduct(p_free - edge);
  return {H, g};
}
}  // namespace

class LevelTest : public ::testing::TestWithParam<std::string> {};

/// Two levels of one role that differ only in their settings (and l1 may
/// pull toward `plan`), both built along one horizon from one near-limit
/// random state (rng): what one term adds is the difference of their QPs.
struct LevelPair {
  LevelPair(const RobotModel& model, const ControllerSettings& s0, const ControllerSettings& s1,
            int N, detail::LevelRole role, std::mt19937& rng,
            const detail::PlanTargets* plan = nullptr)
      : l0(model, s0, N, role, role == detail::LevelRole::Low, kQp),
        l1(model, s1, N, role, role == detail::LevelRole::Low, kQp),
        rs(random_sequence(model, N, false, rng, true)),
        h(N, model.nv(), true),
        ref(two_phase_task(), rs.kin.p, rs.kin.R),
        lb(-model.limits().a_max),
        ub(model.limits().a_max) {
    l1.set_plan(plan);
    load(h, rs, s0.dt);
    build();
  }
  /// Both levels' build steps from the pair's state.
  void build() {
    l0.build(h, 0.0, rs.q0, rs.v0, rs.kin.R, ref, lb, ub, rs.a_prev);
    l1.build(h, 0.0, rs.q0, rs.v0, rs.kin.R, ref, lb, ub, rs.a_prev);
  }
  detail::Level l0, l1;
  RandomSequence rs;
  detail::Horizon h;
  TaskReference ref;
  Vector lb, ub;  ///< the first input's box: +-a_max
};

// The structured builds give the dense definition's H and g to rounding,
// for every role, with a terminal weight and a phase switch inside the
// horizon: all J_k equal (Toeplitz path) and J_k along a random joint
// trajectory (own rank-update kernel); N = 1 (Eigen's rank update). H is
// exactly symmetric.
void check_structured_build(const std::string& robot, bool fixed_model) {
  const RobotModel model = load_robot(robot);
  const int nv = model.nv();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const bool near_limit : {false, true})
    for (const double terminal : {1.0, 5.0})
      for (const auto role :
           {detail::LevelRole::High, detail::LevelRole::Low, detail::LevelRole::Weighted})
        for (const int N : {1, 2, 10}) {
          ControllerSettings s;
          s.task.terminal_weight = terminal;
          s.regularisation.jerk_time = 0.01;
          s.limit_margin.fraction = near_limit ? 0.1 : 0.0;
          // The damping's target velocity has its own test (below).
          s.regularisation.velocity_feedforward = false;
          const bool priority = role == detail::LevelRole::Low;
          detail::Level level(model, s, N, role, priority, kQp);
          detail::Horizon h(N, nv, true);
          const RandomSequence rs = random_sequence(model, N, fixed_model, rng, near_limit);
          const TaskReference ref(two_phase_task(), rs.kin.p, rs.kin.R);
          load(h, rs, s.dt);
          const Vector lb = -0.5 * model.limits().a_max, ub = model.limits().a_max;
          level.build(h, 0.0, rs.q0, rs.v0, rs.kin.R, ref, lb, ub, rs.a_prev);
          ASSERT_EQ(h.fixed, fixed_model && N > 1);
          const auto [H, g] = dense_cost(level.model(), level.data(), h, rs.a_prev);
          const QpProblem& f = level.problem();
          EXPECT_LT(rel_diff(f.H, H), 1e-12) << "N " << N << " role " << int(role);
          EXPECT_LT(rel_diff(f.g, g), 1e-12) << "N " << N << " role " << int(role);
          EXPECT_TRUE((f.H - f.H.transpose()).cwiseAbs().maxCoeff() <= 0.0) << "H symmetric";
          // The reference kernel (Eigen's rank updates) on the same rows.
          detail::LevelData ref_data = level.data();
          detail::gauss_newton_reference(level.model(), ref_data, h, ref_data.w);
          const Matrix Hgn = ref_data.Hs.selfadjointView<Eigen::Lower>();
          const Matrix G = h.G;
          EXPECT_LT(rel_diff(Hgn, G.transpose() * level.data().w.asDiagonal() * G), 1e-12);
          // The priority rows' data: pose errors of an input sequence.
          if (priority) {
            Vector a(N * nv), e(6 * N);
            for (int i = 0; i < a.size(); ++i) a[i] = u(rng);
            level.pose_errors(h, a, e);
            const Vector y = h.y0 + G * a;
            for (int k = 0; k < N; ++k)
              EXPECT_LT((e.segment<6>(6 * k) -
                         (y.segment<6>(12 * k) - level.data().yref.segment<6>(12 * k)))
                            .norm(),
                        1e-12 * (1.0 + y.segment<6>(12 * k).norm()));
          }
        }
}

TEST_P(LevelTest, FixedModelBuildMatchesTheDefinition) { check_structured_build(GetParam(), true); }

TEST_P(LevelTest, TimeVaryingBuildMatchesTheDefinition) {
  check_structured_build(GetParam(), false);
}

// hmpc's low level built on its refinement (build_cost_on: H_base +
// G'W_add G) is the low level built alone, to rounding, along a random
// time-varying model with a phase switch and a terminal weight inside the
// horizon; and where the rows do not nest (the low level without the
// high-priority cost) it falls back to the full build: the same numbers.
TEST_P(LevelTest, LowLevelBuiltOnTheRefinementMatchesItsOwnBuild) {
  const RobotModel model = load_robot(GetParam());
  const int nv = model.nv();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const bool keeps_high : {true, false})
    for (const int N : {1, 3, 10}) {
      SCOPED_TRACE("N " + std::to_string(N) + (keeps_high ? " nested" : " not nested"));
      ControllerSettings s;
      s.task.terminal_weight = 4.0;
      s.hierarchy.low_level_keeps_high_cost = keeps_high;
      s.limit_margin.fraction = N == 10 ? 0.1 : 0.0;
      detail::Level refine(model, s, N, detail::LevelRole::High, false, kQp);
      detail::Level alone(model, s, N, detail::LevelRole::Low, true, kQp);
      detail::Level on(model, s, N, detail::LevelRole::Low, true, kQp);
      detail::Horizon h(N, nv, true);
      const RandomSequence rs = random_sequence(model, N, false, rng, N == 10);
      const Vector &q0 = rs.q0, &v0 = rs.v0;
      load(h, rs, s.dt);
      // A reference 5 cm off (so the saturation acts on some steps).
      const TaskReference ref(two_phase_task(), rs.kin.p + Vector3(0.05, -0.02, 0.01), rs.kin.R);
      const Vector lb = -0.5 * model.limits().a_max, ub = model.limits().a_max;
      refine.build(h, 0.0, q0, v0, rs.kin.R, ref, lb, ub, rs.a_prev);
      alone.build(h, 0.0, q0, v0, rs.kin.R, ref, lb, ub, rs.a_prev);
      on.build_constraints(h, q0, v0, lb, ub);
      on.take_targets(refine, ref);
      on.build_cost_on(refine, h, rs.a_prev);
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
      alone.pose_errors(h, x, ea);
      on.pose_errors(h, x, eb);
      EXPECT_EQ(ea, eb);
      // Rows that do not nest: build_cost_on is the full build, bit for bit.
      if (!keeps_high) {
        EXPECT_EQ(b.H, a.H);
        EXPECT_EQ(b.g, a.g);
      }
    }
}

// The limit margin: with limit_margin_fraction = f and look-ahead T braking
// times the QP's quadratic form of a level minus that of the same level
// without it is 1/2 sum w (p_k,i - edge_i)^2, p_k,i = q_k,i + T (v_max,i /
// a_max,i) v_k,i, over the joints and
// steps whose free p lies d deep in the band (up to a constant), w = wm
// min(1, d / (f range / 2)), wm = 1/tol^2 on a Low level, times
// mpc_secondary_ratio on the Weighted one, none on a High level.
TEST_P(LevelTest, LimitMarginIsHalfItsWeightTimesTheSquaredDepthIntoTheBand) {
  const RobotModel model = load_robot(GetParam());
  const int nv = model.nv(), N = 10;
  const JointLimits& L = model.limits();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const double T : {0.0, 0.7})
    for (const auto role :
         {detail::LevelRole::High, detail::LevelRole::Low, detail::LevelRole::Weighted}) {
      ControllerSettings s0, s1;
      // The band also weights the damping's target velocity (its own test).
      s0.regularisation.velocity_feedforward = s1.regularisation.velocity_feedforward = false;
      s0.limit_margin.fraction = 0.0;
      s1.limit_margin.fraction = 0.15;
      s1.limit_margin.tolerance = 0.02;
      s1.limit_margin.lookahead = T;
      const LevelPair pair(model, s0, s1, N, role, rng);
      const detail::Level &l0 = pair.l0, &l1 = pair.l1;
      const double wm = role == detail::LevelRole::High ? 0.0
                        : role == detail::LevelRole::Low
                            ? 1.0 / (0.02 * 0.02)
                            : s1.task.mpc_secondary_ratio / (0.02 * 0.02);
      EXPECT_DOUBLE_EQ(l1.model().wm, wm);
      EXPECT_EQ(l0.model().wm, 0.0);
      // T braking times: T_i = T v_max,i / a_max,i seconds, per joint.
      const JointLimits& Lc = l1.model().limits;
      Vector Ti(N * nv);
      for (int r = 0; r < N * nv; ++r) Ti[r] = T * Lc.v_max[r % nv] / Lc.a_max[r % nv];
      const Vector qf = l1.data().q_free + Ti.cwiseProduct(l1.data().v_free);
      int in_band = 0;
      auto margin = [&](const Vector& a) {
        const Vector q = qf + (l1.model().Sq + Ti.asDiagonal() * l1.model().Sv) * a;
        double c = 0;
        for (int r = 0; r < N * nv; ++r) {
          const int i = r % nv;
          const double f = 0.15 * (L.q_max[i] - L.q_min[i]);
          const double lo = L.q_min[i] + f, hi = L.q_max[i] - f;
          const auto w = [&](double depth) { return wm * std::min(1.0, depth / (0.5 * f)); };
          if (qf[r] < lo) c += 0.5 * w(lo - qf[r]) * (q[r] - lo) * (q[r] - lo);
          if (qf[r] > hi) c += 0.5 * w(qf[r] - hi) * (q[r] - hi) * (q[r] - hi);
        }
        return c;
      };
      for (int r = 0; r < N * nv; ++r) {
        const int i = r % nv;
        const double f = 0.15 * (L.q_max[i] - L.q_min[i]);
        in_band += (qf[r] < L.q_min[i] + f || qf[r] > L.q_max[i] - f) ? 1 : 0;
      }
      // The near-limit state puts two joints' positions in the band; with the
      // look-ahead, the velocity may carry one of them out of it.
      EXPECT_GE(in_band, T == 0.0 ? 2 * N : N) << "joints in the band, T " << T;
      EXPECT_LT(in_band, N * nv) << "some joints outside the band, T " << T;
      auto form = [](const QpProblem& p, const Vector& a) {
        return 0.5 * a.dot(p.H * a) + p.g.dot(a);
      };
      const Vector zero = Vector::Zero(N * nv);
      for (int trial = 0; trial < 5; ++trial) {
        Vector a(N * nv);
        for (int i = 0; i < a.size(); ++i) a[i] = L.a_max[i % nv] * u(rng);
        const double got = form(l1.problem(), a) - form(l0.problem(), a);
        const double want = margin(a) - margin(zero);
        EXPECT_NEAR(got, want, 1e-9 * (1.0 + std::abs(want))) << "role " << int(role) << " T " << T;
      }
    }
}

// The damping's target velocity (regularisation_velocity_feedforward): the
// level with it and the one without have the same H, and g differs by
// -dt R_v sum_{k > j} qdot_ff,k on block j. Each qdot_ff,k read back from
// that difference must minimise, by finite differences of its own
// definition, phi_k(v) = sum_i w_i (J_k,i v - xdot_ref,k,i)^2 + sum_j
// R_v,j M_j v_j^2 over step k's high-priority rows, M_j = 1 + K (d_j /
// ramp_j)^2 with d_j the depth of the joint's look-ahead in its margin band
// and xdot_ref scaled by the step's error saturation. The near-limit state puts joints in the band,
// so M is not all ones.
TEST_P(LevelTest, VelocityFeedforwardIsTheWeightedLeastNormTaskVelocity) {
  const RobotModel model = load_robot(GetParam());
  const int nv = model.nv(), N = 10;
  std::mt19937 rng(17);
  for (const double K : {0.0, 100.0})
    for (const auto role :
         {detail::LevelRole::High, detail::LevelRole::Low, detail::LevelRole::Weighted}) {
      ControllerSettings s0, s1;
      s0.regularisation.velocity_feedforward = false;
      s0.limit_margin.fraction = s1.limit_margin.fraction = 0.15;
      s1.regularisation.velocity_limit_weight = K;
      const LevelPair pair(model, s0, s1, N, role, rng);
      const detail::Level &l0 = pair.l0, &l1 = pair.l1;
      const detail::Horizon& h = pair.h;
      EXPECT_EQ(l1.problem().H, l0.problem().H) << "role " << int(role);
      const detail::LevelModel& m = l1.model();
      const detail::LevelData& d = l1.data();
      const Vector dg = l1.problem().g - l0.problem().g;
      // dg_j = -dt R_v sum_{k > j} qdot_ff,k: qdot_ff,k = (dg_k - dg_{k-1}) / (dt R_v).
      const double dt = s1.dt;
      double largest = 0.0;
      int deep = 0;
      for (int k = 1; k <= N; ++k) {
        Vector vff = -dg.segment((k - 1) * nv, nv);
        if (k < N) vff += dg.segment(k * nv, nv);
        vff = vff.cwiseQuotient(dt * m.rv);
        largest = std::max(largest, vff.cwiseAbs().maxCoeff());
        Vector M = Vector::Ones(nv);
        for (int j = 0; j < nv; ++j) {
          const double T = m.lookahead[j];
          const double pf = d.q_free[(k - 1) * nv + j] + T * d.v_free[(k - 1) * nv + j];
          const double depth = std::max({m.band_lo[j] - pf, pf - m.band_hi[j], 0.0});
          M[j] += K * std::pow(depth / m.band_ramp[j], 2);
          deep += depth > 0 ? 1 : 0;
        }
        auto phi = [&](const Vector& v) {
          double c = 0.0;
          for (int i = 0; i < 6; ++i) {
            // The task's weights, not the level's (which may weigh 0).
            const double w = i < 3 ? 1.0 / std::pow(s1.task.position_tolerance, 2)
                                   : 1.0 / std::pow(s1.task.orientation_tolerance, 2);
            if (!d.high_mask[k - 1][i]) continue;
            const double e = h.J[k - 1].row(i).dot(v) -
                             d.sat_scale[2 * (k - 1) + i / 3] * d.yref[12 * (k - 1) + 6 + i];
            c += w * e * e;
          }
          for (int j = 0; j < nv; ++j) c += m.rv[j] * M[j] * v[j] * v[j];
          return c;
        };
        // phi is quadratic: central differences are exact up to rounding.
        const double eps = 1e-4;
        Vector grad(nv), grad0(nv);
        for (int j = 0; j < nv; ++j) {
          Vector e = Vector::Zero(nv);
          e[j] = eps;
          grad[j] = (phi(vff + e) - phi(vff - e)) / (2 * eps);
          grad0[j] = (phi(e) - phi(-e)) / (2 * eps);
        }
        EXPECT_LE(grad.norm(), 1e-6 * (1.0 + grad0.norm()))
            << "step " << k << " role " << int(role) << " K " << K;
      }
      EXPECT_GT(largest, 1e-3) << "the reference moves: qdot_ff is not zero";
      EXPECT_GT(deep, 0) << "no joint in its band: the weights are not exercised";
    }
}

// The acceleration-change penalty: the QP's quadratic form of a level with
// regularisation_jerk_time = tau minus that of the same level without it is
// 1/2 sum_k R_j (a_k - a_{k-1})^2 (a_{-1} = the previous acceleration), with
// R_j = (tau / (a_max dt))^2, up to a constant.
// The pull toward the planner's plan is, in the QP's terms, the sum over
// the horizon of |(v_k - v_plan,k) + (q_k - q_plan,k) / planner_dt|^2 times
// the plan's weight f and planner_weight R_v / 2, q_k and v_k rolled out
// from the state: for random input sequences a, 1/2 a' dH a + dg' a (the
// QPs' difference with and without the plan) equals f(a) - f(0) of that
// sum, on every role. Without a valid plan, or at f = 0, the QP is that of
// the level without a planner.
TEST_P(LevelTest, PlanPullIsTheWeightedDistanceOfTheRolloutToThePlan) {
  const RobotModel model = load_robot(GetParam());
  const int nv = model.nv(), N = 10;
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const auto role :
       {detail::LevelRole::High, detail::LevelRole::Low, detail::LevelRole::Weighted}) {
    ControllerSettings s0, s1;
    s1.planner.horizon = 3.0;
    s1.planner.weight = 37.0;
    detail::PlanTargets plan;
    plan.q = Matrix::NullaryExpr(nv, N, [&] { return u(rng); });
    plan.v = Matrix::NullaryExpr(nv, N, [&] { return u(rng); });
    plan.valid = true;
    plan.weight = 0.6;
    LevelPair pair(model, s0, s1, N, role, rng, &plan);
    const RandomSequence& rs = pair.rs;
    const Matrix dH = pair.l1.problem().H - pair.l0.problem().H;
    const Vector dg = pair.l1.problem().g - pair.l0.problem().g;
    const Vector& rv = pair.l1.model().rv;
    const auto f = [&](const Vector& a) {
      Matrix Q(nv, N + 1), V(nv, N + 1), A(nv, N);
      Q.col(0) = rs.q0;
      V.col(0) = rs.v0;
      detail::rollout(s1.dt, a, Q, V, A);
      double c = 0.0;
      for (int k = 1; k <= N; ++k)
        for (int i = 0; i < nv; ++i) {
          const double r =
              (V(i, k) - plan.v(i, k - 1)) + (Q(i, k) - plan.q(i, k - 1)) / s1.planner.dt;
          c += 0.5 * plan.weight * s1.planner.weight * rv[i] * r * r;
        }
      return c;
    };
    const Vector zero = Vector::Zero(N * nv);
    for (int trial = 0; trial < 3; ++trial) {
      const Vector a = Vector::NullaryExpr(N * nv, [&] { return u(rng); });
      const double qp = 0.5 * a.dot(dH * a) + dg.dot(a);
      const double want = f(a) - f(zero);
      EXPECT_NEAR(qp, want, 1e-9 * (1.0 + std::abs(want))) << "role " << int(role);
    }
    for (const bool valid : {false, true}) {
      plan.valid = valid;
      plan.weight = valid ? 0.0 : 1.0;
      pair.build();
      EXPECT_LT((pair.l1.problem().g - pair.l0.problem().g).cwiseAbs().maxCoeff(),
                1e-12 * (1.0 + pair.l0.problem().g.cwiseAbs().maxCoeff()))
          << "role " << int(role) << " valid " << valid;
      EXPECT_LT((pair.l1.problem().H - pair.l0.problem().H).cwiseAbs().maxCoeff(),
                1e-12 * (1.0 + pair.l0.problem().H.cwiseAbs().maxCoeff()))
          << "role " << int(role) << " valid " << valid;
    }
  }
}

TEST_P(LevelTest, AccelerationChangePenaltyIsTheSumOfSquaredChanges) {
  const RobotModel model = load_robot(GetParam());
  const int nv = model.nv(), N = 10;
  ControllerSettings s0, s1;
  s0.regularisation.jerk_time = 0.0;
  s1.regularisation.jerk_time = 0.02;
  detail::Level l0(model, s0, N, detail::LevelRole::High, false, kQp);
  detail::Level l1(model, s1, N, detail::LevelRole::High, false, kQp);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  Vector q0 = model.home(), v0 = Vector::Zero(nv), ap(nv);
  for (int j = 0; j < nv; ++j) ap[j] = u(rng);
  KinematicsData kin(model);
  compute_kinematics(model, kin, q0, v0);
  const TaskReference ref(two_phase_task(), kin.p, kin.R);
  const detail::Horizon h = fixed_horizon(N, kin, v0, s0.dt);
  for (detail::Level* l : {&l0, &l1})
    l->build(h, 0.0, q0, v0, kin.R, ref, -model.limits().a_max, model.limits().a_max, ap);
  auto qp_cost = [](const QpProblem& p, const Vector& a) {
    return 0.5 * a.dot(p.H * a) + p.g.dot(a);
  };
  auto penalty = [&](const Vector& a) {
    double c = 0;
    for (int k = 0; k < N; ++k)
      for (int j = 0; j < nv; ++j) {
        const double prev = k == 0 ? ap[j] : a[(k - 1) * nv + j];
        const double rj =
            std::pow(s1.regularisation.jerk_time / (model.limits().a_max[j] * s1.dt), 2);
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
TEST_P(LevelTest, AccelerationChangePenaltyIsOffForAOneStepHorizon) {
  const RobotModel model = load_robot(GetParam());
  const int nv = model.nv();
  ControllerSettings s0, s1;
  s0.regularisation.jerk_time = 0.0;
  s1.regularisation.jerk_time = 0.05;
  detail::Level l0(model, s0, 1, detail::LevelRole::High, false, kQp);
  detail::Level l1(model, s1, 1, detail::LevelRole::High, false, kQp);
  KinematicsData kin(model);
  compute_kinematics(model, kin, model.home(), Vector::Zero(nv));
  const TaskReference ref(two_phase_task(), kin.p, kin.R);
  const detail::Horizon h = fixed_horizon(1, kin, Vector::Zero(nv), s0.dt);
  for (detail::Level* l : {&l0, &l1})
    l->build(h, 0.0, model.home(), Vector::Zero(nv), kin.R, ref, -model.limits().a_max,
             model.limits().a_max, Vector::Constant(nv, 0.3));
  EXPECT_EQ(l0.problem().H, l1.problem().H);
  EXPECT_EQ(l0.problem().g, l1.problem().g);
}

namespace {
/// Weighted norms of the position and orientation parts of step k's error.
std::pair<double, double> weighted_norms(const Vector& e, int k, const ControllerSettings& s) {
  return {e.segment<3>(6 * k).norm() / s.task.position_tolerance,
          e.segment<3>(6 * k + 3).norm() / s.task.orientation_tolerance};
}
}  // namespace

// Error saturation: the free-response pose error (pose_errors of a = 0) of
// every step is the unsaturated one shortened to error_saturation
// tolerances, direction kept, both for position and orientation; inside the
// band nothing changes; H does not depend on it (targets move, weights do
// not); and the high, low and refinement roles see the same saturated error
// (hmpc's priority rows compare them).
TEST_P(LevelTest, ErrorSaturationShortensTheFreeResponseErrorOnly) {
  const RobotModel model = load_robot(GetParam());
  const int nv = model.nv(), N = 10;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  Vector q0 = model.home(), v0(nv);
  for (int j = 0; j < nv; ++j) v0[j] = 0.2 * u(rng);
  KinematicsData kin(model);
  compute_kinematics(model, kin, q0, v0);
  const detail::Horizon h = fixed_horizon(N, kin, v0, ControllerSettings{}.dt);
  const Vector zero_a = Vector::Zero(nv);
  // Reference 0.3 m / 0.3 rad away with a band of 3 tolerances (saturated),
  // and a band wider than every error (1e5 tolerances: nothing changes).
  for (const double c : {3.0, 1e5}) {
    SCOPED_TRACE(c);
    const double offset = 0.3;
    const Vector3 p_start = kin.p + offset * Vector3(0.6, -0.48, 0.64);
    const Matrix3 R_start = exp3(Vector3(-0.8, 0.0, 0.6) * offset) * kin.R;
    const TaskReference ref(two_phase_task(), p_start, R_start);
    ControllerSettings off, on;
    off.task.error_saturation = 0.0;
    on.task.error_saturation = c;
    const auto roles = {detail::LevelRole::High, detail::LevelRole::Low};
    std::vector<Vector> errs;
    for (const auto role : roles)
      for (const ControllerSettings* st : {&off, &on}) {
        detail::Level l(model, *st, N, role, false, kQp);
        l.build(h, 0.0, q0, v0, kin.R, ref, -model.limits().a_max, model.limits().a_max, zero_a);
        Vector e(6 * N);
        l.pose_errors(h, Vector::Zero(N * nv), e);
        errs.push_back(e);
        if (st == &off) {
          detail::Level l_on(model, on, N, role, false, kQp);
          l_on.build(h, 0.0, q0, v0, kin.R, ref, -model.limits().a_max, model.limits().a_max,
                     zero_a);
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

// The priority rows (set_priority) as intervals of each high row's pose
// error e = G_r a + c: with no stated noise the inequality |e| <= |e*| +
// tol; with a stated noise whose band n = margin_sigmas |J0_i| (noise_q +
// (k + 1) dt noise_v) covers |e*|, the equality e* +- tol; in between, e*
// and a room of 2 (|e*| - n) on the side of zero.
TEST_P(LevelTest, PriorityRowsGrantTheInequalitysRoomOnlyBeyondTheStatedNoise) {
  const RobotModel model = load_robot(GetParam());
  const int nv = model.nv(), N = 10;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  detail::Horizon h(N, nv, true);
  const RandomSequence rs = random_sequence(model, N, false, rng);
  const TaskReference ref(two_phase_task(), rs.kin.p, rs.kin.R);
  const Vector lb = -0.5 * model.limits().a_max, ub = model.limits().a_max;
  Vector a(N * nv), e_star(6 * N);
  for (int i = 0; i < a.size(); ++i) a[i] = 0.1 * u(rng);
  // The moderate noise: a position noise whose band is the median of |e*|
  // over the rows (velocity noise 0), so that rows lie on both sides.
  double moderate = 0.0, large = 0.0;
  {
    ControllerSettings s;
    detail::Level level(model, s, N, detail::LevelRole::Low, true, kQp);
    load(h, rs, s.dt);
    level.build(h, 0.0, rs.q0, rs.v0, rs.kin.R, ref, lb, ub, rs.a_prev);
    level.pose_errors(h, a, e_star);
    std::vector<double> ratio;
    for (int k = 0; k < N; ++k)
      for (int i = 0; i < 6; ++i)
        if (level.data().high_mask[k][i])
          ratio.push_back(std::abs(e_star[6 * k + i]) /
                          (s.arm.margin_sigmas * h.J[0].row(i).norm()));
    ASSERT_GE(ratio.size(), 4u);
    std::nth_element(ratio.begin(), ratio.begin() + ratio.size() / 2, ratio.end());
    moderate = ratio[ratio.size() / 2];
    // The large one: a band over every row's |e*|.
    large = 2.0 * *std::max_element(ratio.begin(), ratio.end());
    ASSERT_LT(large, 0.05);  // inside the margin check of controller_limits
  }
  for (const double noise_q : {0.0, large, moderate}) {
    ControllerSettings s;
    s.arm.position_noise = noise_q;
    s.arm.velocity_noise = noise_q == large ? 1e-3 : 0.0;
    detail::Level level(model, s, N, detail::LevelRole::Low, true, kQp);
    load(h, rs, s.dt);
    level.build(h, 0.0, rs.q0, rs.v0, rs.kin.R, ref, lb, ub, rs.a_prev);
    level.pose_errors(h, a, e_star);
    level.set_priority(h, e_star);
    const QpProblem& qp = level.problem();
    const double tol = s.hierarchy.priority_tolerance;
    int inside = 0, beyond = 0;
    for (int k = 0; k < N; ++k)
      for (int i = 0; i < 6; ++i) {
        if (!level.data().high_mask[k][i]) continue;
        const int r = level.model().m_joint + 6 * k + i;
        const double scale = h.G.row(12 * k + i).norm() / qp.A.row(r).norm();
        const double c = level.data().residual[12 * k + i];
        const double lo = qp.lbA[r] * scale + c, hi = qp.ubA[r] * scale + c;
        const double es = e_star[6 * k + i];
        const double band = s.arm.margin_sigmas * h.J[0].row(i).norm() *
                            (s.arm.position_noise + (k + 1) * s.dt * s.arm.velocity_noise);
        const double room = 2.0 * std::max(std::abs(es) - band, 0.0);
        const double eps = 1e-9 * (1.0 + std::abs(es));
        EXPECT_NEAR(lo, (es >= 0 ? es - room : es) - tol, eps)
            << noise_q << " k " << k << " i " << i;
        EXPECT_NEAR(hi, (es >= 0 ? es : es + room) + tol, eps)
            << noise_q << " k " << k << " i " << i;
        if (noise_q == 0.0) {  // the inequality
          EXPECT_NEAR(lo, -std::abs(es) - tol, eps);
          EXPECT_NEAR(hi, std::abs(es) + tol, eps);
        } else if (noise_q == large) {  // the equality
          EXPECT_NEAR(hi - lo, 2 * tol, eps);
        }
        (std::abs(es) > band ? beyond : inside) += 1;
      }
    if (noise_q == moderate) {
      EXPECT_GT(inside, 0);
      EXPECT_GT(beyond, 0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, LevelTest,
                         ::testing::Values("robots/B.yaml", "robots/D.yaml", "robots/ur5.yaml"));
