#pragma once
/// \file robot_model.hpp
/// The constant kinematic model of a serial arm and the description it is
/// built from. Robot files (YAML) are read by the io layer
/// (hmpc/io/robot_file.hpp). Pinocchio stays behind this header (pimpl):
/// include cost is Eigen only.
#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hmpc/common.hpp"
#include "hmpc/robot/modules.hpp"

namespace hmpc {

/// Joint limits, one entry per joint (size nv), symmetric bounds for v and a.
struct JointLimits {
  Vector q_min;  ///< rad
  Vector q_max;  ///< rad
  Vector v_max;  ///< rad/s, > 0; |qdot| <= v_max
  Vector a_max;  ///< rad/s^2, > 0; |qddot| <= a_max
};

/// The rigid body one chain joint moves: its child link with every link
/// fixed to it or locked below it (before the next chain joint), as the
/// physics plant simulates it. Mass in kg, the centre of mass in the
/// joint's frame (m), the rotational inertia about the centre of mass in
/// the joint's frame (kg m^2).
struct BodyInertia {
  std::string link;  ///< the URDF link the joint moves (its child link)
  double mass = 0.0;
  Vector3 com = Vector3::Zero();
  Matrix3 inertia = Matrix3::Zero();
};

/// Paper's evaluation limits (section IV): +-2.75 rad, 2.0 rad/s, 0.5 rad/s^2.
struct DefaultLimits {
  static constexpr double position = 2.75;
  static constexpr double velocity = 2.0;
  static constexpr double acceleration = 0.5;
};

/// Bounds of the arms RobotModel builds, checked before Pinocchio walks the
/// URDF (docs/errors.md): the controllers' QPs grow with the DoF, and
/// Pinocchio's URDF parser recurses once per joint of the tree.
struct RobotBounds {
  static constexpr int max_dof = 64;           ///< joints on the base-to-ee chain
  static constexpr int max_urdf_links = 1000;  ///< links of a URDF
  static constexpr int max_urdf_depth = 256;   ///< joints from the root to any link
  /// m: a module's length, and in a URDF each joint's distance from the one
  /// before it and the ee frame's from the last joint.
  static constexpr double max_segment_length = 10.0;
  /// Each joint's limits as the model ends up with them (from the robot
  /// file, else the URDF, else DefaultLimits), checked by effect: a range
  /// outside these makes the controllers' QPs ill-scaled or overflows what
  /// is computed from it (the home rule, the margins). Position: |lower|,
  /// |upper| <= max_position (rad, or m for a prismatic joint) and upper -
  /// lower >= min_range; velocity in [min_rate, max_velocity] rad/s;
  /// acceleration in [min_rate, max_acceleration] rad/s^2; effort in
  /// [0, max_effort] N m (0: none given; only the physics plant reads it).
  static constexpr double max_position = 100.0;
  static constexpr double min_range = 1e-3;
  static constexpr double min_rate = 1e-3;
  static constexpr double max_velocity = 1e3;
  static constexpr double max_acceleration = 1e4;
  static constexpr double max_effort = 1e5;
};

/// The rule that picks a home when a robot file gives none (docs/modules.md,
/// "Home pose"), the same on every platform: `samples` poses drawn uniformly
/// (seeded) in the middle `central_fraction` of each joint's range, each
/// scored by its dexterity (the smallest singular value of the 6 x nv
/// Jacobian, world axes, position rows divided by the farthest sampled ee
/// distance from the first joint; the 3 position rows alone when nv < 6).
/// Of the 64 most dexterous (those with the ee at or above the base's
/// z = 0 plane first), the one with the most room: of 26 points at
/// room_fraction x that farthest distance around its ee, how many lie within
/// 0.05 x it of the ee of a sample at least a quarter as dexterous as the best.
struct HomeRule {
  int samples = 4096;             ///< candidate poses, >= 1
  double central_fraction = 0.5;  ///< in (0, 1]: 0.5 keeps a quarter of the range on each side
  /// The room the ee needs around the home, as a fraction of the farthest
  /// sampled ee distance from the first joint.
  double room_fraction = 0.25;
  std::uint64_t seed = 1;
};

/// What a robot YAML says, resolved: either form (a) URDF or (b) modules
/// (io::load_robot_description reads one; describe_modular_robot builds one
/// in code).
struct RobotDescription {
  std::string name;
  std::filesystem::path source;     ///< the YAML file (empty when built in code)
  std::filesystem::path urdf_path;  ///< form (a): resolved URDF path; empty for (b)
  std::string urdf_xml;             ///< the URDF text (read, or generated from modules)
  std::string ee_frame;             ///< frame name in the URDF
  std::vector<Module> modules;      ///< form (b) only
  Vector home;                      ///< rad, one per controlled joint (unused when home_auto)
  /// No `home:` in the file, or `home: auto`: the model picks one by HomeRule.
  bool home_auto = false;
  /// Form (a): chain joints the file locks (`lock: {joint: value}`), in the
  /// file's order; rad (revolute) or m (prismatic), inside the URDF's range.
  std::vector<std::pair<std::string, double>> lock;
  // Overrides from `limits:`, every joint alike (NaN = not given: the URDF's
  // values, else the defaults): position +-rad, velocity rad/s,
  // acceleration rad/s^2, effort N m.
  double limit_position = std::numeric_limits<double>::quiet_NaN();
  double limit_velocity = std::numeric_limits<double>::quiet_NaN();
  double limit_acceleration = std::numeric_limits<double>::quiet_NaN();
  double limit_effort = std::numeric_limits<double>::quiet_NaN();
  // Per-joint overrides from `limits:` lists (empty = not given; else one
  // entry per controlled joint, locked joints excluded, in the order of
  // RobotModel::joint_names(); the count is checked against nv when the
  // model is built). They take precedence over the URDF's values.
  std::vector<std::array<double, 2>> limit_position_each;  ///< [lower, upper], rad, lower < upper
  std::vector<double> limit_velocity_each;                 ///< rad/s, > 0
  std::vector<double> limit_acceleration_each;             ///< rad/s^2, > 0
  std::vector<double> limit_effort_each;                   ///< N m, > 0
  // 1-based lines of the fields in `source` (-1: unknown or built in code), so
  // errors found when the model is built (home length, home outside limits,
  // ee_frame missing) can still name the line.
  int name_line = -1;
  int home_line = -1;
  int modules_line = -1;
  int urdf_line = -1;
  int ee_frame_line = -1;
  int limits_line = -1;
  int lock_line = -1;
  /// Lines of limits.position, .velocity, .acceleration, .effort.
  std::array<int, 4> limit_lines = {-1, -1, -1, -1};
};

/// Form (b): check `d.modules` (not empty, an active module, end_effector
/// last) and `d.home` (one angle per active module), then set d.ee_frame to
/// "ee_link" and d.urdf_xml to the chain's URDF (limits: d.limit_position
/// and d.limit_velocity, else the defaults). Throws InputError naming
/// d.source, the field and d.modules_line / d.home_line.
void assemble_modular_description(RobotDescription& d);

/// Build a description of a modular arm in code (no file).
RobotDescription describe_modular_robot(const std::string& name, const std::vector<Module>& modules,
                                        const Vector& home);

/// The constant model of a serial arm: built once, shared read-only by every
/// workspace. Joints off the base-to-ee_frame chain are locked at 0, chain
/// joints whose URDF range is one value at that value, and the joints of
/// RobotDescription::lock at theirs (reported by
/// locked_joints() and locked_positions(), and logged at LogLevel::Info,
/// hmpc/log.hpp). A frame name shared by a link and a joint (legal URDF)
/// means the link.
class RobotModel {
 public:
  /// Throws InputError naming description.source, the field and its line on
  /// a URDF that does not make a serial arm (malformed, a closed loop,
  /// outside RobotBounds, a joint on the chain that is not revolute or
  /// prismatic or that mimics another; Pinocchio's own refusals included),
  /// a missing ee frame, a `lock:` entry that names no joint of the URDF or
  /// lies outside its range, or a home of the wrong size or outside the
  /// limits.
  explicit RobotModel(const RobotDescription& description);
  ~RobotModel();
  RobotModel(const RobotModel&);
  RobotModel& operator=(const RobotModel&);
  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;

  const std::string& name() const;
  int nq() const;
  int nv() const;
  const JointLimits& limits() const;
  /// rad, size nq: the file's, or HomeRule's choice when it gives none.
  const Vector& home() const;
  /// True when home() was chosen by HomeRule{} (the file gave no home).
  bool home_chosen() const;
  const std::string& ee_frame() const;
  const std::vector<std::string>& joint_names() const;  ///< size nv
  /// Joints locked at load: every joint off the base-to-ee chain (at its
  /// neutral position, 0), every chain joint whose URDF range is one value
  /// (lower == upper: held there) and every joint of the file's `lock:` (at
  /// its value), in the URDF's joint order.
  const std::vector<std::string>& locked_joints() const;
  /// Where each of locked_joints() is held, rad (revolute) or m (prismatic).
  const std::vector<double>& locked_positions() const;
  const RobotDescription& description() const;
  /// Upper bound of the distance from the first joint axis to the ee frame,
  /// m: sum of the chain's segment lengths (scale for regularisation, sweeps).
  double reach() const;
  /// The body each chain joint moves, in chain order (size nv): what the
  /// URDF's <inertial> elements give (a link without one, or with one that
  /// urdfdom cannot read, adds nothing: mass 0).
  std::vector<BodyInertia> moving_bodies() const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const Impl> impl_;
};

}  // namespace hmpc
