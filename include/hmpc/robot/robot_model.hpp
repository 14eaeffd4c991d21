#pragma once
/// \file robot_model.hpp
/// Robot description files (YAML) and the constant kinematic model built from
/// them. Pinocchio stays behind this header (pimpl): include cost is Eigen only.
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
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

/// Paper's evaluation limits (section IV): +-2.75 rad, 2.0 rad/s, 0.5 rad/s^2.
struct DefaultLimits {
  static constexpr double position = 2.75;
  static constexpr double velocity = 2.0;
  static constexpr double acceleration = 0.5;
};

/// What a robot YAML says, resolved: either form (a) URDF or (b) modules.
/// Throws InputError naming the file, the field and the line on bad input.
struct RobotDescription {
  std::string name;
  std::filesystem::path source;     ///< the YAML file (empty when built in code)
  std::filesystem::path urdf_path;  ///< form (a): resolved URDF path; empty for (b)
  std::string urdf_xml;             ///< the URDF text (read, or generated from modules)
  std::string ee_frame;             ///< frame name in the URDF
  std::vector<Module> modules;      ///< form (b) only
  Vector home;                      ///< rad, one per controlled joint
  // Overrides from `limits:` (NaN = not given: URDF values, else the defaults).
  double limit_position = std::numeric_limits<double>::quiet_NaN();
  double limit_velocity = std::numeric_limits<double>::quiet_NaN();
  double limit_acceleration = std::numeric_limits<double>::quiet_NaN();
  // 1-based lines of the fields in `source` (-1: unknown or built in code), so
  // errors found when the model is built (home length, home outside limits,
  // ee_frame missing) can still name the line.
  int home_line = -1;
  int urdf_line = -1;
  int ee_frame_line = -1;
  int limits_line = -1;
};

/// Parse a robot YAML (either form). `package://` URIs in `urdf:` resolve
/// against the installed share folders (example-robot-data).
RobotDescription load_robot_description(const std::filesystem::path& yaml_file);

/// Build a description of a modular arm in code (no file).
RobotDescription describe_modular_robot(const std::string& name, const std::vector<Module>& modules,
                                        const Vector& home);

/// The constant model of a serial arm: built once, shared read-only by every
/// workspace. Joints off the base-to-ee_frame chain are locked at 0 (reported
/// by locked_joints()).
class RobotModel {
 public:
  explicit RobotModel(const RobotDescription& description);
  static RobotModel from_file(const std::filesystem::path& yaml_file);
  ~RobotModel();
  RobotModel(const RobotModel&);
  RobotModel& operator=(const RobotModel&);
  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;

  const std::string& name() const;
  int nq() const;
  int nv() const;
  const JointLimits& limits() const;
  const Vector& home() const;  ///< rad, size nq
  const std::string& ee_frame() const;
  const std::vector<std::string>& joint_names() const;    ///< size nv
  const std::vector<std::string>& locked_joints() const;  ///< joints locked at load
  const RobotDescription& description() const;
  /// Upper bound of the distance from the first joint axis to the ee frame,
  /// m: sum of the chain's segment lengths (scale for regularisation, sweeps).
  double reach() const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const Impl> impl_;
};

}  // namespace hmpc
