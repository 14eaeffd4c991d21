#pragma once
// Private: the Pinocchio side of RobotModel / KinematicsData. Only src/robot/
// (and tests that need Pinocchio directly) include this.
#include <pinocchio/multibody.hpp>

#include "hmpc/robot/kinematics.hpp"
#include "hmpc/robot/robot_model.hpp"

namespace hmpc {

struct RobotModel::Impl {
  RobotDescription description;
  pinocchio::Model model;  ///< reduced: every joint on the base-to-ee chain, nq == nv
  pinocchio::FrameIndex ee_frame_id = 0;
  JointLimits limits;
  Vector home;
  bool home_chosen = false;
  std::vector<std::string> joint_names;
  std::vector<std::string> locked_joints;
  std::vector<double> locked_positions;  ///< rad or m, one per locked joint
  /// Every joint of the URDF's base-to-ee chain, in chain order: whether it
  /// is locked (its URDF range is one value, or the file's lock:) and where.
  struct ChainSlot {
    std::string joint;
    bool locked = false;
    double at = 0.0;  ///< rad or m, when locked
  };
  std::vector<ChainSlot> chain_slots;
  double reach = 0.0;
};

struct KinematicsData::Impl {
  explicit Impl(const pinocchio::Model& model) : data(model) {}
  pinocchio::Data data;
};

}  // namespace hmpc
