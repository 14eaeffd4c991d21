#pragma once
/// \file reach_out.hpp
/// The benchmark's task that passes near a singular configuration
/// (docs/benchmark.md, "Tasks"): from the arm's home the end effector moves
/// in a straight line until the arm is close to a singular configuration
/// (near full extension, typically), and back, rest to rest, its
/// orientation held. "Close" is measured, not assumed: along each of seven
/// candidate lines (away from the first joint, then +-x, +-y, +-z of the
/// world) a walk of small steps, each solved by damped least squares on
/// the position rows of J within the position limits, ends where the
/// smallest singular value of those rows has fallen to a fraction of its
/// value at home; the task takes the shortest line that gets there (if
/// none does, the one that ends with the smallest value). A task file
/// cannot say this (its offsets are the same for every arm), so the task
/// is made per arm and home (`hmpc robots --reach-out DIR` writes it).
#include <string>
#include <vector>

#include "hmpc/robot/robot_model.hpp"
#include "hmpc/task/trajectory.hpp"

namespace hmpc {

struct ReachOutOptions {
  /// The walk ends where sigma_min(J_pos) <= sigma_fraction x its value at
  /// home, in (0, 1).
  double sigma_fraction = 0.25;
  double step = 0.002;         ///< m, the walk's increment, > 0
  double max_distance = 0.45;  ///< m, the longest line walked, >= step
  /// rad: the walk keeps every joint this far inside its position limits
  /// (or at the middle of a narrower range), >= 0.
  double limit_margin = 0.05;
  /// The task's timing (the waypoint rules of docs/tasks.md): m/s, m/s^2, > 0.
  double max_velocity = 0.1, max_acceleration = 0.2;
};

/// Why the walk ended.
enum class ReachOutStop {
  Sigma,      ///< sigma_min fell to the fraction: near a singular configuration
  Limit,      ///< a joint at its (margin-shrunk) position limit stopped the line first
  Distance,   ///< max_distance reached first
  Workspace,  ///< the line left the reachable workspace before sigma fell to the fraction
};
const char* to_string(ReachOutStop s);

struct ReachOut {
  Vector3 direction = Vector3::UnitZ();  ///< unit, world axes: the chosen line
  /// Which candidate: 0 away from the first joint, 1-6 +x, -x, +y, -y, +z, -z.
  int candidate = 0;
  double distance = 0;    ///< m, how far the task reaches out along it
  double sigma_home = 0;  ///< sigma_min(J_pos) at home, m/rad
  double sigma_end = 0;   ///< at the far point (the walk's q there), m/rad
  ReachOutStop stopped_by = ReachOutStop::Sigma;
  Vector q_end;   ///< the walk's joint positions at the far point, rad
  TaskSpec task;  ///< "reach_out": start -> distance x direction -> start, frame start
};

/// The task for `model` at its home: the best of the candidate lines (the
/// file comment). Throws std::invalid_argument on bad options, and when no
/// candidate line gets one step out of home.
ReachOut make_reach_out(const RobotModel& model, const ReachOutOptions& options = {});

/// The candidate lines in order: away from the first joint (unit, from its
/// origin to the end effector at home; +z if they coincide), then +x, -x,
/// +y, -y, +z, -z of the world.
std::vector<Vector3> reach_out_directions(const RobotModel& model);

/// The walk along one unit `direction` from home; `task` is set when the
/// walk got at least one step out (distance > 0). Throws
/// std::invalid_argument on bad options or a direction that is not unit.
ReachOut reach_out_along(const RobotModel& model, const Vector3& direction,
                         const ReachOutOptions& options = {});

}  // namespace hmpc
