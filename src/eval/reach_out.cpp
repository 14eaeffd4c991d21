#include "hmpc/eval/reach_out.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "hmpc/robot/kinematics.hpp"

namespace hmpc {

const char* to_string(ReachOutStop s) {
  switch (s) {
    case ReachOutStop::Sigma:
      return "sigma";
    case ReachOutStop::Limit:
      return "limit";
    case ReachOutStop::Distance:
      return "distance";
    case ReachOutStop::Workspace:
      return "workspace";
  }
  return "?";
}

namespace {

void check(const ReachOutOptions& o) {
  const auto bad = [](const char* what) {
    throw std::invalid_argument(std::string("reach_out: ") + what);
  };
  if (!(o.sigma_fraction > 0 && o.sigma_fraction < 1)) bad("sigma_fraction must be in (0, 1)");
  if (!(o.step > 0 && std::isfinite(o.step))) bad("step must be finite and > 0");
  if (!(o.max_distance >= o.step && std::isfinite(o.max_distance)))
    bad("max_distance must be finite and >= step");
  if (!(o.limit_margin >= 0 && std::isfinite(o.limit_margin)))
    bad("limit_margin must be finite and >= 0");
  if (!(o.max_velocity > 0 && o.max_acceleration > 0 && std::isfinite(o.max_velocity) &&
        std::isfinite(o.max_acceleration)))
    bad("max_velocity and max_acceleration must be finite and > 0");
}

/// Damped least squares on the position rows from q toward `target`, each
/// iterate clamped into [lo, hi]; a joint that a step pushes past a bound
/// is held there, left out of the later steps' Jacobian, so the other
/// joints carry the line. Returns whether |error| < tol, and in `at_bound`
/// whether some joint was held at a bound.
bool solve_position(const RobotModel& model, KinematicsData& kin, Vector& q, const Vector3& target,
                    const Vector& lo, const Vector& hi, bool& at_bound) {
  constexpr int kIterations = 100;
  constexpr double kTol = 1e-7, kDamping = 1e-4;
  const int nv = model.nv();
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jp(3, nv);
  std::vector<char> held(nv, 0);
  at_bound = false;
  for (int it = 0; it < kIterations; ++it) {
    compute_pose_jacobian(model, kin, q);
    const Vector3 e = target - kin.p;
    if (e.norm() < kTol) return true;
    Jp = kin.J.topRows(3);
    for (int j = 0; j < nv; ++j)
      if (held[j]) Jp.col(j).setZero();
    const Matrix3 A = Jp * Jp.transpose() + kDamping * kDamping * Matrix3::Identity();
    const Vector dq = Jp.transpose() * A.ldlt().solve(e);
    for (int j = 0; j < nv; ++j) {
      const double next = q[j] + dq[j];
      if (next < lo[j] || next > hi[j]) {
        held[j] = 1;
        at_bound = true;
      }
      q[j] = std::clamp(next, lo[j], hi[j]);
    }
  }
  compute_pose_jacobian(model, kin, q);
  return (target - kin.p).norm() < kTol;
}

/// The walk along one direction from home.
ReachOut walk(const RobotModel& model, KinematicsData& kin, const Vector3& direction,
              const Vector3& p0, double sigma_home, const Vector& lo, const Vector& hi,
              const ReachOutOptions& o) {
  ReachOut r;
  r.direction = direction;
  r.sigma_home = sigma_home;
  r.sigma_end = sigma_home;
  r.q_end = model.home();
  r.stopped_by = ReachOutStop::Distance;
  Vector q = model.home();
  const int steps = static_cast<int>(std::floor(o.max_distance / o.step + 1e-9));
  for (int k = 1; k <= steps; ++k) {
    const double d = k * o.step;
    bool at_bound = false;
    Vector qk = q;
    if (!solve_position(model, kin, qk, p0 + d * direction, lo, hi, at_bound)) {
      // The line leaves what the box lets the arm reach: a joint held at
      // its limit, or past the workspace's edge.
      r.stopped_by = at_bound ? ReachOutStop::Limit : ReachOutStop::Workspace;
      break;
    }
    q = qk;
    r.distance = d;
    r.q_end = q;
    r.sigma_end = smallest_singular_value(kin.J, 0, 3);
    if (r.sigma_end <= o.sigma_fraction * sigma_home) {
      r.stopped_by = ReachOutStop::Sigma;
      break;
    }
  }
  return r;
}

struct Box {
  Vector lo, hi;
};

/// The walk's box: the limits less the margin, never excluding home.
Box walk_box(const RobotModel& model, const ReachOutOptions& o) {
  const int nv = model.nv();
  const JointLimits& L = model.limits();
  const Vector& home = model.home();
  Box b{Vector(nv), Vector(nv)};
  for (int j = 0; j < nv; ++j) {
    b.lo[j] = L.q_min[j] + o.limit_margin;
    b.hi[j] = L.q_max[j] - o.limit_margin;
    if (b.lo[j] > b.hi[j]) b.lo[j] = b.hi[j] = 0.5 * (L.q_min[j] + L.q_max[j]);
    b.lo[j] = std::min(b.lo[j], home[j]);
    b.hi[j] = std::max(b.hi[j], home[j]);
  }
  return b;
}

/// r's task: out along its line and back.
void set_task(ReachOut& r, const ReachOutOptions& o) {
  std::vector<Waypoint> w(3);
  w[1].p = r.distance * r.direction;
  r.task.name = "reach_out";
  r.task.frame = TaskFrame::Start;
  r.task.path =
      make_waypoint_trajectory(w, WaypointLimits::from_linear(o.max_velocity, o.max_acceleration));
  TaskPhase ph;
  ph.t_end = r.task.path->duration();
  ph.t_motion_end = ph.t_end;
  r.task.phases = {ph};
}

}  // namespace

std::vector<Vector3> reach_out_directions(const RobotModel& model) {
  KinematicsData kin(model);
  compute_pose(model, kin, model.home());
  const std::vector<Vector3> pts = chain_points(model, model.home());
  const Vector3 out = kin.p - pts.at(1);
  std::vector<Vector3> d = {out.norm() > 1e-6 ? Vector3(out.normalized()) : Vector3::UnitZ()};
  for (int i = 0; i < 3; ++i)
    for (double sgn : {1.0, -1.0}) d.push_back(sgn * Vector3::Unit(i));
  return d;
}

ReachOut reach_out_along(const RobotModel& model, const Vector3& direction,
                         const ReachOutOptions& o) {
  check(o);
  if (!(direction.allFinite() && std::abs(direction.norm() - 1.0) < 1e-9))
    throw std::invalid_argument("reach_out: the direction must be a unit vector");
  const Box b = walk_box(model, o);
  KinematicsData kin(model);
  compute_pose_jacobian(model, kin, model.home());
  const Vector3 p0 = kin.p;
  ReachOut r = walk(model, kin, direction, p0, smallest_singular_value(kin.J, 0, 3), b.lo, b.hi, o);
  if (r.distance > 0) set_task(r, o);
  return r;
}

ReachOut make_reach_out(const RobotModel& model, const ReachOutOptions& o) {
  check(o);
  const std::vector<Vector3> directions = reach_out_directions(model);
  // The shortest line on which sigma falls to the fraction; if none does,
  // the one that ends with the smallest sigma (the first on ties).
  ReachOut r;
  bool have = false;
  for (std::size_t i = 0; i < directions.size(); ++i) {
    ReachOut c = reach_out_along(model, directions[i], o);
    c.candidate = static_cast<int>(i);
    if (c.distance <= 0) continue;
    const bool c_hits = c.stopped_by == ReachOutStop::Sigma;
    const bool r_hits = have && r.stopped_by == ReachOutStop::Sigma;
    const bool better = !have || (c_hits && !r_hits) ||
                        (c_hits && r_hits && c.distance < r.distance) ||
                        (!c_hits && !r_hits && c.sigma_end < r.sigma_end);
    if (better) {
      r = std::move(c);
      have = true;
    }
  }
  if (!have)
    throw std::invalid_argument(
        "reach_out: " + model.name() + " cannot move its end effector from home along any of the " +
        std::to_string(directions.size()) + " candidate lines within its limits");
  return r;
}

}  // namespace hmpc
