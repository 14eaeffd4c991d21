#include "hmpc/planning/viability.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hmpc {
namespace {

// Largest a such that the state one period later, (q1, v1), satisfies
// q1 + max(v1, 0)^2 / (2A) <= qmax. f(a) = q1 + max(v1,0)^2/(2A) is
// non-decreasing in a, so the answer is the root of f(a) = qmax.
double upper_viable(double q, double v, double qmax, double A, double dt) {
  const double a_stop = -v / dt;  // v1 = 0 exactly
  const double q_at_stop = q + v * dt + 0.5 * a_stop * dt * dt;
  if (q_at_stop > qmax) {
    // Even stopping within this period overshoots: the root lies where v1 < 0,
    // f(a) = q1(a) is linear there.
    return 2.0 * (qmax - q - v * dt) / (dt * dt);
  }
  // v1 >= 0 branch: alpha a^2 + beta a + gamma = 0, take the larger root.
  const double alpha = dt * dt / (2.0 * A);
  const double beta = 0.5 * dt * dt + v * dt / A;
  const double gamma = q + v * dt + v * v / (2.0 * A) - qmax;
  const double disc = std::max(0.0, beta * beta - 4.0 * alpha * gamma);
  // Numerically stable form of (-beta + sqrt(disc)) / (2 alpha).
  const double s = std::sqrt(disc);
  const double root = beta > 0 ? (-2.0 * gamma) / (beta + s) : (-beta + s) / (2.0 * alpha);
  return std::max(root, a_stop);
}

// Bounds of one joint; see viable_acceleration_bounds. dv >= 0: the true
// velocity may exceed v by up to dv either way, so the braking distance is
// that of |v| + dv: with (q~, v~) = (q - dv dt, v + dv), q~ + v~ dt + a dt^2/2
// is the successor's position and v~ + a dt its velocity plus dv, and the
// one-sided solver below applies unchanged (mirrored for the lower limit).
void joint_viable_bounds(double q, double v, double q_min, double q_max, double vmax, double A,
                         double dt, double dv, double& lo, double& hi) {
  // A hair inside the limits so that round-off never reports a violation.
  constexpr double kMargin = 1e-9;
  const double qmax = q_max - kMargin;
  const double qmin = q_min + kMargin;
  hi = std::min({A, (vmax - v) / dt, upper_viable(q - dv * dt, v + dv, qmax, A, dt)});
  // Mirror the problem (q -> -q, v -> -v) for the lower limit.
  lo = std::max({-A, (-vmax - v) / dt, -upper_viable(-q - dv * dt, -v + dv, -qmin, A, dt)});
  if (!(lo <= hi)) {
    // Not viable (or NaN): the middle of the conflicting bounds, within
    // [-A, A]: an outward motion brakes at A, a joint at rest beyond a limit
    // returns inward at A. The controller reports StateOutOfLimits when the
    // state is beyond the robot's own limits.
    const double mid = 0.5 * (lo + hi);
    lo = hi = std::isfinite(mid) ? std::clamp(mid, -A, A) : 0.0;
  }
}

}  // namespace

void viable_acceleration_bounds(const JointLimits& limits, double dt,
                                const Eigen::Ref<const Vector>& q,
                                const Eigen::Ref<const Vector>& v, Eigen::Ref<Vector> lb,
                                Eigen::Ref<Vector> ub, double dv) {
  assert(q.size() == limits.q_max.size() && v.size() == q.size());
  assert(lb.size() == q.size() && ub.size() == q.size() && dv >= 0);
  for (Eigen::Index j = 0; j < q.size(); ++j)
    joint_viable_bounds(q[j], v[j], limits.q_min[j], limits.q_max[j], limits.v_max[j],
                        limits.a_max[j], dt, dv, lb[j], ub[j]);
}

bool is_viable(const JointLimits& limits, const Eigen::Ref<const Vector>& q,
               const Eigen::Ref<const Vector>& v, double tol) {
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    const double A = limits.a_max[j];
    if (!std::isfinite(q[j]) || !std::isfinite(v[j])) return false;
    if (std::abs(v[j]) > limits.v_max[j] + tol) return false;
    const double up = std::max(v[j], 0.0), dn = std::min(v[j], 0.0);
    if (q[j] + up * up / (2 * A) > limits.q_max[j] + tol) return false;
    if (q[j] - dn * dn / (2 * A) < limits.q_min[j] - tol) return false;
  }
  return true;
}

void braking_acceleration(const JointLimits& limits, double dt, const Eigen::Ref<const Vector>& q,
                          const Eigen::Ref<const Vector>& v, Eigen::Ref<Vector> qddot, double dv) {
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    double lo, hi;
    joint_viable_bounds(q[j], v[j], limits.q_min[j], limits.q_max[j], limits.v_max[j],
                        limits.a_max[j], dt, dv, lo, hi);
    qddot[j] = std::isfinite(v[j]) ? std::clamp(-v[j] / dt, lo, hi) : 0.0;
  }
}

void limit_margin_band(const JointLimits& limits, double fraction, Vector& lo, Vector& hi) {
  lo = limits.q_min + fraction * (limits.q_max - limits.q_min);
  hi = limits.q_max - fraction * (limits.q_max - limits.q_min);
}

}  // namespace hmpc
