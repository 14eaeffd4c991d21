// Viability of the commanded acceleration (include/hmpc/control/safety.hpp).
#include <gtest/gtest.h>

#include <random>

#include "hmpc/control/safety.hpp"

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
