// Viability of the commanded acceleration (include/hmpc/control/safety.hpp).
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>

#include "hmpc/control/controller.hpp"
#include "hmpc/control/safety.hpp"
#include "hmpc/io/robot_file.hpp"

using namespace hmpc;

namespace {
JointLimits paper_limits(int n) {
  JointLimits L;
  L.q_min = Vector::Constant(n, -2.75);
  L.q_max = Vector::Constant(n, 2.75);
  L.v_max = Vector::Constant(n, 2.0);
  L.a_max = Vector::Constant(n, 0.5);
  return L;
}

// Exact integration of one held acceleration, as the simulator does.
void advance(double dt, Vector& q, Vector& v, const Vector& a) {
  q += dt * v + 0.5 * dt * dt * a;
  v += dt * a;
}
}  // namespace

TEST(Safety, EveryAccelerationInTheBoundsKeepsTheStateViable) {
  const int n = 1;
  const JointLimits L = paper_limits(n);
  const double dt = 0.01;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uq(-2.75, 2.75), uv(-2.0, 2.0), u01(0, 1);
  int viable_states = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Vector q(n), v(n), lb(n), ub(n);
    q << uq(rng);
    v << uv(rng);
    if (!is_viable(L, q, v)) continue;
    ++viable_states;
    viable_acceleration_bounds(L, dt, q, v, lb, ub);
    ASSERT_LE(lb[0], ub[0]) << "empty interval from a viable state q=" << q[0] << " v=" << v[0];
    ASSERT_GE(lb[0], -L.a_max[0] - 1e-12);
    ASSERT_LE(ub[0], L.a_max[0] + 1e-12);
    for (double s : {0.0, 1.0, u01(rng)}) {
      Vector a(n), q1 = q, v1 = v;
      a << lb[0] + s * (ub[0] - lb[0]);
      advance(dt, q1, v1, a);
      ASSERT_TRUE(is_viable(L, q1, v1, 1e-9)) << "q=" << q[0] << " v=" << v[0] << " a=" << a[0];
    }
  }
  EXPECT_GT(viable_states, 5000);
}

TEST(Safety, BoundsAreTightAtTheBrakingCurve) {
  // On the braking parabola q + v^2/(2A) = q_max the only admissible
  // accelerations brake at (almost) the limit.
  const JointLimits L = paper_limits(1);
  const double dt = 0.01, v = 1.5;
  Vector q(1), vv(1), lb(1), ub(1);
  q << 2.75 - v * v / (2 * 0.5);
  vv << v;
  viable_acceleration_bounds(L, dt, q, vv, lb, ub);
  EXPECT_NEAR(ub[0], -0.5, 1e-6);
}

TEST(Safety, BrakingFromFullSpeedStopsInsideTheLimits) {
  // Full speed 2 rad/s at 0.5 rad/s^2 needs 4 rad: start where that just fits.
  const JointLimits L = paper_limits(1);
  const double dt = 0.01;
  Vector q(1), v(1), a(1);
  q << 2.75 - 4.0 - 1e-6;
  v << 2.0;
  ASSERT_TRUE(is_viable(L, q, v));
  double q_peak = q[0];
  for (int k = 0; k < 600; ++k) {
    braking_acceleration(L, dt, q, v, a);
    ASSERT_LE(std::abs(a[0]), 0.5 + 1e-12);
    advance(dt, q, v, a);
    q_peak = std::max(q_peak, q[0]);
  }
  EXPECT_LE(q_peak, 2.75 + 1e-9);
  EXPECT_NEAR(v[0], 0.0, 1e-9);
}

TEST(Safety, NonViableStateBrakes) {
  const JointLimits L = paper_limits(2);
  Vector q(2), v(2), lb(2), ub(2);
  q << 2.7, 0.0;
  v << 1.9, 0.0;  // needs 3.6 rad to stop: not viable
  EXPECT_FALSE(is_viable(L, q, v));
  viable_acceleration_bounds(L, 0.01, q, v, lb, ub);
  EXPECT_DOUBLE_EQ(lb[0], ub[0]);
  EXPECT_DOUBLE_EQ(ub[0], -0.5);
  EXPECT_LE(lb[1], 0.0);
  EXPECT_GE(ub[1], 0.0);
}

TEST(Safety, AJointAtRestBeyondALimitIsPushedBackInward) {
  // A measured state beyond a (tightened) limit at rest: the recovery
  // acceleration returns it inward at up to A instead of holding it there.
  const JointLimits L = paper_limits(2);
  Vector q(2), v(2), lb(2), ub(2);
  q << 2.76, -2.76;
  v << 0.0, 0.0;
  EXPECT_FALSE(is_viable(L, q, v));
  viable_acceleration_bounds(L, 0.01, q, v, lb, ub);
  EXPECT_DOUBLE_EQ(lb[0], -0.5);
  EXPECT_DOUBLE_EQ(ub[0], -0.5);
  EXPECT_DOUBLE_EQ(lb[1], 0.5);
  EXPECT_DOUBLE_EQ(ub[1], 0.5);
  braking_acceleration(L, 0.01, q, v, lb);
  EXPECT_DOUBLE_EQ(lb[0], -0.5);
}

TEST(Safety, WithAVelocityUncertaintyEverySuccessorIsViableForEveryTrueVelocity) {
  // The bounds for dv keep the successor viable whatever the true velocity
  // within dv of the measured one: the braking distance is taken at |v| + dv
  // (and the velocity limit lowered by dv, as controller_limits() does).
  const JointLimits L = paper_limits(1);
  const double dt = 0.01, dv = 0.02;
  JointLimits Lc = L;
  Lc.v_max.array() -= dv;
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> uq(-2.75, 2.75), uv(-2.0, 2.0), u01(0.0, 1.0);
  Vector q(1), v(1), lb(1), ub(1), lb0(1), ub0(1);
  int tested = 0, tighter = 0;
  for (int i = 0; i < 20000; ++i) {
    q[0] = uq(gen);
    v[0] = uv(gen);
    Vector vp = v, vm = v;
    vp[0] += dv;
    vm[0] -= dv;
    if (!is_viable(L, q, vp) || !is_viable(L, q, vm) || !is_viable(Lc, q, v)) continue;
    viable_acceleration_bounds(Lc, dt, q, v, lb, ub, dv);
    viable_acceleration_bounds(Lc, dt, q, v, lb0, ub0);
    if (!(lb[0] <= ub[0])) continue;
    ASSERT_GE(lb[0], lb0[0] - 1e-12);
    ASSERT_LE(ub[0], ub0[0] + 1e-12);
    tighter += ub[0] < ub0[0] - 1e-9 || lb[0] > lb0[0] + 1e-9;
    for (const double s : {0.0, 0.5, 1.0, u01(gen)}) {
      const double a = lb[0] + s * (ub[0] - lb[0]);
      Vector q1(1), v1(1);
      q1[0] = q[0] + v[0] * dt + 0.5 * a * dt * dt;
      for (const double d : {-dv, 0.0, dv}) {
        v1[0] = v[0] + a * dt + d;
        ASSERT_TRUE(is_viable(L, q1, v1, 1e-9))
            << "q " << q[0] << " v " << v[0] << " a " << a << " true dv " << d;
      }
    }
    ++tested;
  }
  EXPECT_GT(tested, 5000);
  EXPECT_GT(tighter, 20);  // the uncertainty did change the bounds
}

TEST(Safety, ControllerLimitsAreTheRobotsMinusTheMarginsAndRefuseMarginsThatEatTheRange) {
  const JointLimits L = paper_limits(3);
  ControllerSettings s;
  const JointLimits same = controller_limits(L, s);
  EXPECT_EQ(same.q_max, L.q_max);
  EXPECT_EQ(same.q_min, L.q_min);
  EXPECT_EQ(same.v_max, L.v_max);
  s.arm.position_noise = 1e-3;
  s.arm.velocity_noise = 1e-2;
  s.arm.servo_position_error = 2e-4;
  s.arm.servo_velocity_error = 3e-3;
  const Margins m = limit_margins(s);
  EXPECT_DOUBLE_EQ(m.position, 4.5 * (1e-3 + 0.01 * 1e-2) + 2e-4);
  EXPECT_DOUBLE_EQ(m.velocity, 4.5 * 1e-2 + 3e-3);
  const JointLimits t = controller_limits(L, s);
  for (int j = 0; j < 3; ++j) {
    EXPECT_DOUBLE_EQ(t.q_max[j], 2.75 - m.position);
    EXPECT_DOUBLE_EQ(t.q_min[j], -2.75 + m.position);
    EXPECT_DOUBLE_EQ(t.v_max[j], 2.0 - m.velocity);
    EXPECT_DOUBLE_EQ(t.a_max[j], L.a_max[j]);
  }
  s = ControllerSettings{};
  s.arm.position_noise = 0.9;  // 4.05 rad of margin on a 5.5 rad range
  try {
    controller_limits(L, s);
    ADD_FAILURE() << "a margin larger than the range was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("position_noise"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("joint 0"), std::string::npos) << e.what();
  }
  s = ControllerSettings{};
  s.arm.servo_velocity_error = 1.9;
  EXPECT_THROW(controller_limits(L, s), std::invalid_argument);
  // A controller refuses such settings at setup.
  const RobotModel model = load_robot("robots/B.yaml");
  s = ControllerSettings{};
  s.arm.position_noise = 0.9;
  EXPECT_THROW(make_controller(ControllerKind::Hmpc, model, s), std::invalid_argument);
}
