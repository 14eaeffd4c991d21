// Task trajectories (paper section II-A): waypoint segments with a quintic
// time-scaling (eq. 1) and SO(3) geodesics (eq. 2), and the spiral.
#include "hmpc/task/trajectory.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "hmpc/math/so3.hpp"

namespace hmpc {
namespace {

constexpr double kPi = std::numbers::pi;

// Quintic rest-to-rest time-scaling s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on
// tau in [0, 1]: s, ds/dtau, d2s/dtau2.
struct Scaling {
  double s, ds, dds;
};
Scaling quintic(double tau) {
  const double t2 = tau * tau, t3 = t2 * tau;
  return {t3 * (10.0 - 15.0 * tau + 6.0 * t2), 30.0 * t2 * (1.0 - 2.0 * tau + t2),
          60.0 * tau - 180.0 * t2 + 120.0 * t3};
}
// max ds/dtau = 15/8 (tau = 1/2); max |d2s/dtau2| = 10/sqrt(3) (tau = 1/2 -+ sqrt(3)/6).
constexpr double kMaxDs = 15.0 / 8.0;
const double kMaxDds = 10.0 / std::sqrt(3.0);

// Shortest T for a quintic over `length` with |v| <= vmax, |a| <= amax:
// vmax = length kMaxDs / T, amax = length kMaxDds / T^2.
double quintic_time(double length, double vmax, double amax) {
  if (length <= 0.0) return 0.0;
  return std::max(length * kMaxDs / vmax, std::sqrt(length * kMaxDds / amax));
}

void check_limit(double value, const char* field) {
  if (!std::isfinite(value) || value <= 0.0) {
    std::ostringstream m;
    m << "must be a finite number > 0, got " << value;
    throw InputError("", field, m.str());
  }
}

void rest_at(const Vector3& p, const Matrix3& R, TaskSample& out) {
  out.p = p;
  out.R = R;
  out.v.setZero();
  out.a.setZero();
  out.w.setZero();
  out.dw.setZero();
  out.phase = 0;
}

class SpiralTrajectory final : public Trajectory {
 public:
  explicit SpiralTrajectory(const SpiralSpec& s) : T_(s.duration), r_(s.radius) {
    check_limit(s.radius, "spiral.radius");
    check_limit(s.turns, "spiral.turns");
    check_limit(s.duration, "spiral.duration");
    if (!std::isfinite(s.pitch)) throw InputError("", "spiral.pitch", "must be finite");
    if (!s.axis.allFinite() || s.axis.norm() < 1e-9)
      throw InputError("", "spiral.axis", "must be a finite, non-zero 3-vector");
    ax_ = s.axis.normalized();
    // e1: the world axis least aligned with `axis` (first on ties), made
    // perpendicular. axis z -> e1 = x, e2 = y: the centre is at -radius x.
    int k = 0;
    ax_.cwiseAbs().minCoeff(&k);
    e1_ = (Vector3::Unit(k) - ax_.dot(Vector3::Unit(k)) * ax_).normalized();
    e2_ = ax_.cross(e1_);
    Theta_ = 2.0 * kPi * s.turns;
    h_ = s.pitch / (2.0 * kPi);
    // Overflowing inputs (turns 1e308, ...) would give NaN samples: reject.
    const double size = Theta_ * (r_ + std::abs(h_));  // bounds |p| and |dp/ds|
    if (!std::isfinite(size) || !std::isfinite(Theta_ * size / (T_ * T_)) ||
        !std::isfinite(size / (T_ * T_)))
      throw InputError("", "spiral", "radius, pitch, turns and duration overflow the path");
  }
  double duration() const override { return T_; }
  void sample(double t, TaskSample& out) const override {
    const double tau = t > 0.0 ? std::min(t / T_, 1.0) : 0.0;  // NaN: the start
    const Scaling q = quintic(tau);
    const double th = Theta_ * q.s, dth = Theta_ * q.ds / T_, ddth = Theta_ * q.dds / (T_ * T_);
    const double c = std::cos(th), s = std::sin(th);
    // p(th) = r (cos th - 1) e1 + r sin th e2 + h th axis; p(0) = 0.
    const Vector3 dp = r_ * (-s * e1_ + c * e2_) + h_ * ax_;  // dp/dth
    const Vector3 ddp = -r_ * (c * e1_ + s * e2_);            // d2p/dth2
    out.p = r_ * (c - 1.0) * e1_ + r_ * s * e2_ + (h_ * th) * ax_;
    out.v = dp * dth;
    out.a = ddp * (dth * dth) + dp * ddth;
    out.R.setIdentity();
    out.w.setZero();
    out.dw.setZero();
    out.phase = 0;
  }

 private:
  double T_, r_, Theta_ = 0, h_ = 0;
  Vector3 ax_, e1_, e2_;
};

}  // namespace

Matrix3 rpy_to_matrix(const Vector3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vector3::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Vector3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vector3::UnitX()))
      .toRotationMatrix();
}

WaypointTrajectory::WaypointTrajectory(const std::vector<Waypoint>& wps,
                                       const WaypointLimits& limits)
    : limits_(limits) {
  check_limit(limits.max_velocity, "max_velocity");
  check_limit(limits.max_acceleration, "max_acceleration");
  check_limit(limits.max_angular_velocity, "max_angular_velocity");
  check_limit(limits.max_angular_acceleration, "max_angular_acceleration");
  if (wps.size() < 2)
    throw InputError("", "waypoints",
                     "needs at least 2 waypoints, got " + std::to_string(wps.size()));
  for (std::size_t i = 0; i < wps.size(); ++i) {
    const Matrix3& R = wps[i].R;
    if (!wps[i].p.allFinite() || !R.allFinite())
      throw InputError("", "waypoints[" + std::to_string(i) + "]", "non-finite value");
    if ((R.transpose() * R - Matrix3::Identity()).norm() > 1e-6 || R.determinant() < 0)
      throw InputError("", "waypoints[" + std::to_string(i) + "]", "R is not a rotation matrix");
  }
  seg_.reserve(wps.size() - 1);
  times_.reserve(wps.size());
  times_.push_back(0.0);
  for (std::size_t i = 0; i + 1 < wps.size(); ++i) {
    Segment s;
    s.p0 = wps[i].p;
    s.dp = wps[i + 1].p - wps[i].p;
    s.R0 = wps[i].R;
    s.phi = log3(wps[i].R.transpose() * wps[i + 1].R);
    s.phi_w = s.R0 * s.phi;
    const double L = s.dp.norm(), th = s.phi.norm();
    if (L < 1e-9 && th < 1e-9)
      throw InputError("", "waypoints[" + std::to_string(i + 1) + "]",
                       "same position and orientation as the previous waypoint");
    s.T = std::max(quintic_time(L, limits.max_velocity, limits.max_acceleration),
                   quintic_time(th, limits.max_angular_velocity, limits.max_angular_acceleration));
    if (!std::isfinite(times_.back() + s.T) || !(s.T > 0.0) ||
        !std::isfinite((L + th) / (s.T * s.T)))
      throw InputError("", "waypoints[" + std::to_string(i + 1) + "]",
                       "segment duration is not finite (values out of range)");
    seg_.push_back(s);
    times_.push_back(times_.back() + s.T);
  }
  p_end_ = wps.back().p;
  R_end_ = wps.back().R;
}

void WaypointTrajectory::sample(double t, TaskSample& out) const {
  if (!(t > 0.0)) {  // also NaN: hold the start
    rest_at(seg_.front().p0, seg_.front().R0, out);
    return;
  }
  if (t >= times_.back()) {
    rest_at(p_end_, R_end_, out);
    return;
  }
  // Segment k with times_[k] <= t < times_[k+1]; a boundary time starts the
  // next segment at s = 0, i.e. exactly at its waypoint.
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - times_.begin()) - 1;
  assert(k < seg_.size());
  const Segment& s = seg_[k];
  const Scaling q = quintic(std::clamp((t - times_[k]) / s.T, 0.0, 1.0));
  const double sd = q.ds / s.T, sdd = q.dds / (s.T * s.T);
  out.p = s.p0 + q.s * s.dp;
  out.v = sd * s.dp;
  out.a = sdd * s.dp;
  // eq. 2 with t/T replaced by s(tau): R = R0 exp(s phi). Body rate phi sd;
  // world rate R phi sd = R0 phi sd because exp(s phi) phi = phi.
  out.R = s.R0 * exp3(q.s * s.phi);
  out.w = sd * s.phi_w;
  out.dw = sdd * s.phi_w;
  out.phase = 0;
}

std::shared_ptr<const Trajectory> make_waypoint_trajectory(const std::vector<Waypoint>& waypoints,
                                                           const WaypointLimits& limits) {
  return std::make_shared<const WaypointTrajectory>(waypoints, limits);
}

std::shared_ptr<const Trajectory> make_waypoint_trajectory(const std::vector<Waypoint>& waypoints,
                                                           double max_velocity,
                                                           double max_acceleration) {
  return make_waypoint_trajectory(waypoints,
                                  WaypointLimits::from_linear(max_velocity, max_acceleration));
}

std::shared_ptr<const Trajectory> make_spiral_trajectory(const SpiralSpec& spec) {
  return std::make_shared<const SpiralTrajectory>(spec);
}

// ---------------------------------------------------------------------------

PhasedTrajectory::PhasedTrajectory(const Waypoint& start, const std::vector<PhaseMotion>& phases) {
  if (phases.empty()) throw InputError("", "phases", "needs at least one phase");
  if (!start.p.allFinite() || !start.R.allFinite())
    throw InputError("", "start", "non-finite start pose");
  pieces_.reserve(phases.size());
  begin_.reserve(phases.size() + 1);
  begin_.push_back(0.0);
  Waypoint at = start;
  for (std::size_t i = 0; i < phases.size(); ++i) {
    const PhaseMotion& ph = phases[i];
    const std::string f = "phases[" + std::to_string(i) + "]";
    if (!std::isfinite(ph.hold) || ph.hold < 0.0)
      throw InputError("", f + ".hold", "must be a finite number >= 0");
    if (ph.waypoints.empty() && !(ph.hold > 0.0))
      throw InputError("", f, "has no motion and no hold: give waypoints, a target or hold > 0");
    Piece pc;
    pc.start = at;
    if (!ph.waypoints.empty()) {
      std::vector<Waypoint> wps;
      wps.reserve(ph.waypoints.size() + 1);
      wps.push_back(at);
      wps.insert(wps.end(), ph.waypoints.begin(), ph.waypoints.end());
      try {
        pc.motion = std::make_shared<const WaypointTrajectory>(wps, ph.limits);
      } catch (const InputError& e) {
        // The trajectory counts the phase's start as waypoint 0: name the
        // phase's own waypoint instead.
        std::string field = e.field();
        const std::string w = "waypoints[";
        if (field.rfind(w, 0) == 0) {
          const std::size_t close = field.find(']');
          const int k = std::stoi(field.substr(w.size(), close - w.size()));
          field = w + std::to_string(k - 1) + field.substr(close);
          if (k == 1 && e.message().find("same position") != std::string::npos)
            throw InputError("", f + "." + field,
                             "same position and orientation as the phase's start (the "
                             "previous phase's end); use hold to wait");
        }
        throw InputError("", f + "." + field, e.message());
      }
      pc.motion_duration = pc.motion->duration();
      at = ph.waypoints.back();
    }
    const double T = pc.motion_duration + ph.hold;
    if (!std::isfinite(begin_.back() + T))
      throw InputError("", f, "phase duration is not finite (values out of range)");
    pieces_.push_back(std::move(pc));
    begin_.push_back(begin_.back() + T);
  }
}

void PhasedTrajectory::sample(double t, TaskSample& out) const {
  // Phase i with begin_[i] <= t < begin_[i+1]; before 0 (and NaN) the first,
  // from the end on the last (which holds its end pose).
  std::size_t i = 0;
  if (t > 0.0) {
    const auto it = std::upper_bound(begin_.begin(), begin_.end() - 1, t);
    i = static_cast<std::size_t>(it - begin_.begin()) - 1;
    i = std::min(i, pieces_.size() - 1);
  }
  const Piece& pc = pieces_[i];
  if (pc.motion) {
    pc.motion->sample(t - begin_[i], out);  // holds its end pose after its duration
  } else {
    rest_at(pc.start.p, pc.start.R, out);
  }
  out.phase = static_cast<int>(i);
}

namespace {

/// base(speed t): the same path `speed` times faster.
class TimeScaledTrajectory final : public Trajectory {
 public:
  TimeScaledTrajectory(std::shared_ptr<const Trajectory> base, double speed)
      : base_(std::move(base)), k_(speed) {}
  double duration() const override { return base_->duration() / k_; }
  void sample(double t, TaskSample& out) const override {
    base_->sample(k_ * t, out);
    out.v *= k_;
    out.w *= k_;
    out.a *= k_ * k_;
    out.dw *= k_ * k_;
  }

 private:
  std::shared_ptr<const Trajectory> base_;
  double k_;
};

}  // namespace

TaskSpec time_scaled(const TaskSpec& spec, double speed) {
  if (!(speed > 0 && spec.speed * speed <= kMaxTaskSpeed)) {
    char m[128];
    if (spec.speed == 1.0)
      std::snprintf(m, sizeof m, "must be in (0, %g], got %g", kMaxTaskSpeed, speed);
    else
      std::snprintf(m, sizeof m, "must be in (0, %g] with the task's own speed %g, got %g",
                    kMaxTaskSpeed / spec.speed, spec.speed, speed);
    throw InputError(spec.source.string(), "speed", m);
  }
  if (!spec.path) throw InputError(spec.source.string(), "speed", "the task has no path");
  if (spec.duration() / speed < TaskBounds::min_duration) {
    char m[160];
    std::snprintf(m, sizeof m, "%g makes the task last %g s, less than the %g s a task takes",
                  speed, spec.duration() / speed, TaskBounds::min_duration);
    throw InputError(spec.source.string(), "speed", m);
  }
  TaskSpec out = spec;
  if (speed == 1.0) return out;
  out.path = std::make_shared<TimeScaledTrajectory>(spec.path, speed);
  for (TaskPhase& ph : out.phases) {
    ph.t_begin /= speed;
    ph.t_end /= speed;
    ph.t_motion_end /= speed;
  }
  out.speed = spec.speed * speed;
  return out;
}

TaskSpec make_phased_task(const std::string& name, const std::vector<PhaseMotion>& phases,
                          const Waypoint& start, TaskFrame frame) {
  for (std::size_t i = 0; i < phases.size(); ++i) {
    const std::string f = "phases[" + std::to_string(i) + "]";
    if (phases[i].name.empty()) throw InputError("", f + ".name", "must not be empty");
    for (std::size_t j = 0; j < i; ++j)
      if (phases[j].name == phases[i].name)
        throw InputError(
            "", f + ".name",
            "'" + phases[i].name + "' is already the name of phases[" + std::to_string(j) + "]");
    const std::string& g = phases[i].gripper_event;
    if (!g.empty() && g != "open" && g != "close")
      throw InputError("", f + ".gripper", "expected 'open' or 'close', got '" + g + "'");
  }
  auto path = std::make_shared<const PhasedTrajectory>(start, phases);
  TaskSpec spec;
  spec.name = name;
  spec.frame = frame;
  spec.path = path;
  spec.phases.reserve(phases.size());
  for (std::size_t i = 0; i < phases.size(); ++i) {
    TaskPhase ph;
    ph.name = phases[i].name;
    ph.t_begin = path->phase_begin(i);
    ph.t_end = path->phase_begin(i + 1);
    ph.t_motion_end = path->motion_end(i);
    ph.priorities = phases[i].priorities;
    ph.gripper_event = phases[i].gripper_event;
    spec.phases.push_back(ph);
  }
  return spec;
}

// ---------------------------------------------------------------------------

TaskReference::TaskReference(TaskSpec spec, const Vector3& p_start, const Matrix3& R_start)
    : spec_(std::move(spec)), p0_(p_start), R0_(R_start) {
  const std::string file = spec_.source.string();
  if (!spec_.path) throw InputError(file, "path", "task has no trajectory");
  if (spec_.phases.empty()) throw InputError(file, "phases", "task has no phase");
  if (!p0_.allFinite() || !R0_.allFinite())
    throw InputError(file, "start pose", "non-finite start pose");
  if (!((R0_.transpose() * R0_ - Matrix3::Identity()).norm() < 1e-6 && R0_.determinant() > 0))
    throw InputError(file, "start pose", "the start orientation is not a rotation matrix");
  for (std::size_t i = 0; i < spec_.phases.size(); ++i) {
    const TaskPhase& ph = spec_.phases[i];
    const double expected_begin = i == 0 ? 0.0 : spec_.phases[i - 1].t_end;
    if (std::abs(ph.t_begin - expected_begin) > 1e-9 || ph.t_end < ph.t_begin)
      throw InputError(file, "phases[" + std::to_string(i) + "]",
                       "phases must be contiguous and start at 0");
  }
}

const TaskPhase& TaskReference::phase_at(double t) const {
  // Last phase whose window has begun; before 0 the first, after the end the last.
  std::size_t k = 0;
  while (k + 1 < spec_.phases.size() && t >= spec_.phases[k + 1].t_begin) ++k;
  return spec_.phases[k];
}

void TaskReference::sample(double t, TaskSample& out) const {
  spec_.path->sample(t, out);
  if (spec_.frame == TaskFrame::Start) {
    // Offsets in world axes; the relative rotation is applied on the left (in
    // world axes), so d/dt (R_rel R0) = [w_rel] R_rel R0: w and dw unchanged.
    out.p += p0_;
    out.R = out.R * R0_;
  }
  out.phase = static_cast<int>(&phase_at(t) - spec_.phases.data());
}

TaskSpec make_spiral_task_for_reach(double reach_m) {
  if (!(reach_m > 0.0) || !std::isfinite(reach_m))
    throw std::invalid_argument("make_spiral_task_for_reach: reach must be finite and > 0");
  SpiralSpec sp;
  sp.radius = 0.08 * reach_m / 1.3;
  sp.pitch = 0.04 * reach_m / 1.3;
  TaskSpec t;
  t.name = "spiral_scaled";
  t.frame = TaskFrame::Start;
  t.path = make_spiral_trajectory(sp);
  TaskPhase ph;
  ph.t_end = t.path->duration();
  ph.t_motion_end = ph.t_end;
  t.phases = {ph};
  return t;
}

}  // namespace hmpc
