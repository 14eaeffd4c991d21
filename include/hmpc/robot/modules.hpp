#pragma once
/// \file modules.hpp
/// The module library of modular arms (geometry and module data:
/// docs/modules.md) and their assembly into a URDF.
#include <optional>
#include <string>
#include <vector>

#include "hmpc/common.hpp"

namespace hmpc {

enum class ModuleType {
  Yaw,          ///< active, joint axis along the chain
  Elbow,        ///< active, joint axis perpendicular to the chain
  Link,         ///< passive straight link of `length` metres
  Bend,         ///< passive bent link, `angle` degrees (default 45)
  EndEffector,  ///< passive straight offset of `length` metres, carries the ee frame
};

/// One module of a chain, as written in a robot YAML.
struct Module {
  ModuleType type = ModuleType::Link;
  double twist_deg = 0.0;  ///< rotation about the chain axis at the module input, degrees
  double length = 0.0;     ///< Link / EndEffector: metres
  double angle_deg = 45.0; ///< Bend: degrees
  bool is_active() const { return type == ModuleType::Yaw || type == ModuleType::Elbow; }
};

const char* to_string(ModuleType t);

/// Input-connector -> output-connector transform of one module at joint
/// angle `q` (rad, ignored by passive modules), the twist included. Computed
/// from the module tables directly, not through any URDF: tests use it as an
/// independent forward kinematics.
Eigen::Isometry3d module_transform(const Module& m, double q);

/// Input-connector -> joint frame (active modules) with the twist included;
/// the joint rotates about the z axis of this frame.
Eigen::Isometry3d module_joint_frame(const Module& m);

/// Forward kinematics of a module chain from the base to the ee frame,
/// by products of module_transform. `q` holds one angle per active module.
Eigen::Isometry3d chain_forward_kinematics(const std::vector<Module>& modules, const Vector& q);

/// The URDF (XML text) of a module chain. Joints are named `joint_1..n`,
/// links `base_link`, ..., the end-effector frame `ee_link` (a fixed frame
/// at the output of the `end_effector` module, or of the last module).
/// Limits are written from `q_max`, `v_max` (symmetric) for every joint, and
/// `effort` (N m, default: the CONCERT modules' peak torque). Every body
/// carries its module's mass and a solid-cylinder inertia (docs/modules.md,
/// "Dynamics"); connector frames carry none.
inline constexpr double kModuleEffortLimit = 314.0;
std::string modules_to_urdf(const std::string& name, const std::vector<Module>& modules,
                            double q_max, double v_max, double effort = kModuleEffortLimit);

}  // namespace hmpc
