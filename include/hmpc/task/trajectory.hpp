#pragma once
/// \file trajectory.hpp
/// Cartesian task trajectories (paper section II-A): position by polynomial
/// interpolation (eq. 1), orientation by the SO(3) exponential map (eq. 2).
/// Task files (YAML) are read by the io layer (hmpc/io/task_file.hpp).
#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "hmpc/common.hpp"

namespace hmpc {

/// Reference at one instant, world frame (or relative to the start pose
/// before anchoring, see TaskReference).
struct TaskSample {
  Vector3 p = Vector3::Zero();      ///< position, m
  Vector3 v = Vector3::Zero();      ///< linear velocity, m/s
  Vector3 a = Vector3::Zero();      ///< linear acceleration, m/s^2
  Matrix3 R = Matrix3::Identity();  ///< orientation
  Vector3 w = Vector3::Zero();      ///< angular velocity, rad/s, world axes
  Vector3 dw = Vector3::Zero();     ///< angular acceleration, rad/s^2, world axes
  int phase = 0;                    ///< index into TaskSpec::phases
};

/// A time-parametrised path: p(t), R(t) and derivatives for t in [0, duration].
/// Outside that interval it holds the end pose at rest (t > duration) or the
/// start pose (t < 0). sample() does not allocate.
class Trajectory {
 public:
  virtual ~Trajectory() = default;
  virtual double duration() const = 0;  ///< s
  virtual void sample(double t, TaskSample& out) const = 0;
};

/// Rest-to-rest waypoint interpolation. Each segment uses a quintic
/// time-scaling s(tau) (C2, zero velocity and acceleration at waypoints),
/// timed as the shortest duration that keeps |v| <= max_velocity and
/// |a| <= max_acceleration along the segment (and the angular limits
/// max_velocity / kAngularLimitRadius rad/s, max_acceleration /
/// kAngularLimitRadius rad/s^2 on |w|, |dw|, see WaypointLimits). Each
/// segment is a straight line p_i + s (p_{i+1} - p_i). The orientation follows
/// eq. 2 with the same s(tau): R = R_i exp(s log(R_i^T R_{i+1})), whose world
/// angular velocity is w = R_i log(R_i^T R_{i+1}) sdot. Formulas: docs/tasks.md.
/// Waypoint: position (m) and orientation (ee axes in the task frame).
struct Waypoint {
  Vector3 p = Vector3::Zero();
  Matrix3 R = Matrix3::Identity();
};
std::shared_ptr<const Trajectory> make_waypoint_trajectory(const std::vector<Waypoint>& waypoints,
                                                           double max_velocity,
                                                           double max_acceleration);

/// Radius (m) of the default angular limits: a point this far from the
/// rotation axis moves no faster than the linear limits allow, i.e.
/// max_angular_velocity = max_velocity / kAngularLimitRadius (rad/s) and
/// max_angular_acceleration = max_acceleration / kAngularLimitRadius (rad/s^2).
inline constexpr double kAngularLimitRadius = 0.1;

/// Timing limits of a waypoint trajectory. Every segment is timed by all four:
/// the linear ones bound |v|, |a| of the position, the angular ones bound
/// |w|, |dw| of the orientation (needed for segments that only rotate).
/// The ranges a task file's numbers must lie in (checked by the loader,
/// FILE:LINE: FIELD; docs/tasks.md): beyond them a path overflows, or its
/// speeds leave the QPs ill-scaled. Lengths in m, angles in rad, times in s.
struct TaskBounds {
  static constexpr double max_length = 10.0;               ///< spiral radius and |pitch|
  static constexpr double max_turns = 1000.0;              ///< spiral turns, > 0
  static constexpr double min_duration = 1e-3;             ///< spiral duration
  static constexpr double max_duration = 1e6;              ///< spiral duration, phase hold
  static constexpr double max_coordinate = 100.0;          ///< |each waypoint coordinate|, m
  static constexpr double max_angle = 100.0;               ///< |each rpy angle|, rad
  static constexpr double min_rate = 1e-4;                 ///< every speed and acceleration limit
  static constexpr double max_velocity = 10.0;             ///< m/s
  static constexpr double max_acceleration = 1e3;          ///< m/s^2
  static constexpr double max_angular_velocity = 100.0;    ///< rad/s
  static constexpr double max_angular_acceleration = 1e4;  ///< rad/s^2
};

struct WaypointLimits {
  double max_velocity = 0.05;             ///< m/s, > 0
  double max_acceleration = 0.1;          ///< m/s^2, > 0
  double max_angular_velocity = 0.5;      ///< rad/s, > 0
  double max_angular_acceleration = 1.0;  ///< rad/s^2, > 0
  /// Linear limits as given, angular limits by the kAngularLimitRadius rule.
  static WaypointLimits from_linear(double max_velocity, double max_acceleration) {
    return {max_velocity, max_acceleration, max_velocity / kAngularLimitRadius,
            max_acceleration / kAngularLimitRadius};
  }
};

/// Same as above with explicit angular limits. The 3-argument form uses
/// WaypointLimits::from_linear. Throws InputError (field "waypoints" or the
/// limit's name) on fewer than 2 waypoints, non-finite values, non-positive
/// limits or two consecutive identical waypoints.
std::shared_ptr<const Trajectory> make_waypoint_trajectory(const std::vector<Waypoint>& waypoints,
                                                           const WaypointLimits& limits);

/// The concrete type behind make_waypoint_trajectory (dynamic_pointer_cast to
/// it to read the timing). Segment k runs from waypoint k to k+1 over
/// [waypoint_times()[k], waypoint_times()[k+1]].
class WaypointTrajectory final : public Trajectory {
 public:
  WaypointTrajectory(const std::vector<Waypoint>& waypoints, const WaypointLimits& limits);
  double duration() const override { return times_.back(); }
  void sample(double t, TaskSample& out) const override;
  /// Time (s) at which each waypoint is reached: size = number of waypoints,
  /// front() == 0, back() == duration().
  const std::vector<double>& waypoint_times() const { return times_; }
  const WaypointLimits& limits() const { return limits_; }

 private:
  struct Segment {
    Vector3 p0, dp;  ///< start position and displacement, m
    Matrix3 R0;      ///< start orientation
    Vector3 phi;     ///< log(R0^T R1), rad, R0's axes
    Vector3 phi_w;   ///< R0 phi: rotation axis * angle in world axes
    double T;        ///< duration, s
  };
  std::vector<Segment> seg_;
  std::vector<double> times_;
  Vector3 p_end_;
  Matrix3 R_end_;
  WaypointLimits limits_;
};

/// A 3-D spiral (helix) about `axis` through the start point: the path starts
/// at the origin (relative frame) on the circle, winds `turns` times with
/// `radius` m and rises `pitch` m per turn, over `duration` s with a
/// quintic time-scaling (at rest at both ends). Orientation held constant.
struct SpiralSpec {
  double radius = 0.08, pitch = 0.04, turns = 2.0, duration = 30.0;
  Vector3 axis = Vector3::UnitZ();
};
std::shared_ptr<const Trajectory> make_spiral_trajectory(const SpiralSpec& spec);

/// Which of the six task directions [x y z rx ry rz] a level tracks.
using DirectionMask = std::array<bool, 6>;
struct Priorities {
  DirectionMask high{true, true, true, false, false, false};
  DirectionMask low{false, false, false, true, true, true};
};

/// One phase of a task: a time window [t_begin, t_end) with its own
/// priorities. A multi-phase task moves over [t_begin, t_motion_end], then
/// holds its end pose at rest until t_end (the `hold` dwell), then fires its
/// gripper event. Single-phase tasks: t_motion_end == t_end == duration.
struct TaskPhase {
  std::string name = "main";
  double t_begin = 0.0, t_end = 0.0;  ///< s
  double t_motion_end = 0.0;          ///< s, in [t_begin, t_end]
  Priorities priorities;
  std::string gripper_event;  ///< "", "open" or "close" at t_end
};

enum class TaskFrame { Start, World };

/// One phase of a multi-phase task before timing (the `phases:` form of a
/// task file, docs/tasks.md). The phase starts where the previous one ended
/// (the first at `start` of make_phased_task), at rest, and moves through
/// `waypoints` with rest-to-rest quintic segments timed by `limits` (the
/// WaypointTrajectory rules), then dwells `hold` s at its last pose.
struct PhaseMotion {
  std::string name;
  /// Poses after the phase's start, in the task frame; empty = no motion
  /// (then hold must be > 0). No two consecutive poses (counting the start)
  /// may be equal.
  std::vector<Waypoint> waypoints;
  WaypointLimits limits;
  Priorities priorities;
  std::string gripper_event;  ///< "", "open" or "close": fired at the phase's end
  double hold = 0.0;          ///< dwell at the end, s, >= 0
};

/// Piecewise trajectory of chained phases: phase i runs over
/// [phase_begin(i), phase_begin(i+1)); its motion is a WaypointTrajectory
/// starting at the previous phase's end pose, followed by a rest at its end.
/// Position, velocity and acceleration are continuous everywhere (every
/// phase starts and ends at rest at the same pose as its neighbours), and
/// orientation is continuous with zero angular velocity at the boundaries.
/// sample() sets TaskSample::phase to the phase index and does not allocate.
class PhasedTrajectory final : public Trajectory {
 public:
  /// Throws InputError with field "phases[i]..." on an empty list, a phase
  /// without motion and without hold, a negative or non-finite hold, a
  /// waypoint equal to its predecessor, or bad limits.
  PhasedTrajectory(const Waypoint& start, const std::vector<PhaseMotion>& phases);
  double duration() const override { return begin_.back(); }
  void sample(double t, TaskSample& out) const override;
  std::size_t phase_count() const { return pieces_.size(); }
  /// Start time of phase i (s); phase_begin(phase_count()) == duration().
  double phase_begin(std::size_t i) const { return begin_[i]; }
  /// Time at which phase i's motion ends and its hold begins (s).
  double motion_end(std::size_t i) const { return begin_[i] + pieces_[i].motion_duration; }
  /// Pose at the start of phase i (== the end of phase i-1), task frame.
  const Waypoint& phase_start(std::size_t i) const { return pieces_[i].start; }

 private:
  struct Piece {
    Waypoint start;
    std::shared_ptr<const WaypointTrajectory> motion;  ///< null: the phase only holds
    double motion_duration = 0.0;
  };
  std::vector<Piece> pieces_;
  std::vector<double> begin_;  ///< size phase_count() + 1
};

/// A task file, parsed. Positions/rotations are relative to the ee pose at
/// `home` when frame == Start (offsets in world axes; R_world = R_rel * R_home),
/// absolute otherwise.
struct TaskSpec {
  std::string name;
  std::filesystem::path source;
  TaskFrame frame = TaskFrame::Start;
  std::vector<TaskPhase> phases;  ///< at least one, contiguous, covering [0, duration]
  std::shared_ptr<const Trajectory> path;
  /// How much faster than written the path runs (time_scaled(); the task
  /// file's `speed:`): 1 as written, 2 in half the time.
  double speed = 1.0;
  double duration() const { return path ? path->duration() : 0.0; }
};

/// The speeds a task may be run at (TaskSpec::speed): (0, max_speed]; and
/// the scaled duration must stay at least TaskBounds::min_duration.
inline constexpr double kMaxTaskSpeed = 100.0;

/// `spec` run `speed` times faster: the same path in time duration / speed,
/// every phase's window divided by `speed`, velocities times speed,
/// accelerations times speed^2 (p_s(t) = p(speed t)). Scales compose
/// (TaskSpec::speed is the product). Throws InputError (field "speed",
/// the task's file) when the product leaves (0, kMaxTaskSpeed] or is not
/// finite, or the scaled duration is below TaskBounds::min_duration.
TaskSpec time_scaled(const TaskSpec& spec, double speed);

/// A multi-phase task: path = PhasedTrajectory(start, phases), one TaskPhase
/// per PhaseMotion with its window, priorities and gripper event. Phase names
/// must be non-empty and distinct and gripper events "", "open" or "close"
/// (InputError otherwise, field "phases[i].name" / "phases[i].gripper").
TaskSpec make_phased_task(const std::string& name, const std::vector<PhaseMotion>& phases,
                          const Waypoint& start = {}, TaskFrame frame = TaskFrame::Start);

/// The default spiral (SpiralSpec{}: radius 0.08 m, pitch 0.04 m per turn,
/// designed for a reach of about 1.3 m) scaled to an arm of reach `reach_m`
/// (m, > 0), relative to the start pose, one phase tracking position high
/// and orientation low: the task of `hmpc sweep` for random arms.
TaskSpec make_spiral_task_for_reach(double reach_m);

/// Roll-pitch-yaw (rad) to a rotation: R = Rz(yaw) Ry(pitch) Rx(roll), rpy = [roll, pitch, yaw].
Matrix3 rpy_to_matrix(const Vector3& rpy);

/// A task anchored at the robot's start pose: samples in the world frame.
class TaskReference {
 public:
  /// p_start (m) and R_start (a rotation: orthonormal to 1e-6, det > 0), in
  /// the world frame. Throws InputError naming the task's file on a spec
  /// without path or phase, or a start pose that is not finite or not a pose.
  TaskReference(TaskSpec spec, const Vector3& p_start, const Matrix3& R_start);
  double duration() const { return spec_.duration(); }
  const TaskSpec& spec() const { return spec_; }
  /// World-frame sample at t (s); no allocation.
  void sample(double t, TaskSample& out) const;
  /// Phase active at t.
  const TaskPhase& phase_at(double t) const;

 private:
  TaskSpec spec_;
  Vector3 p0_;
  Matrix3 R0_;
};

}  // namespace hmpc
