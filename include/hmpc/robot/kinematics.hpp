#pragma once
/// \file kinematics.hpp
/// Forward kinematics, Jacobian and its time derivative of the end effector.
///
/// Frames: J and Jdot are expressed in the LOCAL_WORLD_ALIGNED frame of the
/// end effector: origin at the ee frame, axes of the world. Rows are
/// [linear (3); angular (3)], so [v; omega] = J(q) qdot with v the velocity
/// of the ee origin and omega the angular velocity, both in world axes.
#include <memory>
#include <vector>

#include "hmpc/common.hpp"
#include "hmpc/math/so3.hpp"  // log3, exp3: the SO(3) maps of pose errors
#include "hmpc/robot/robot_model.hpp"

namespace hmpc {

/// Workspace of one kinematics evaluation: sized from the model at
/// construction, then written by compute_* without heap allocation.
class KinematicsData {
 public:
  explicit KinematicsData(const RobotModel& model);
  ~KinematicsData();
  KinematicsData(KinematicsData&&) noexcept;
  KinematicsData& operator=(KinematicsData&&) noexcept;

  Vector3 p = Vector3::Zero();             ///< oMee translation, world frame, m
  Matrix3 R = Matrix3::Identity();         ///< oMee rotation, ee axes in world
  Eigen::Quaterniond quat{1, 0, 0, 0};     ///< same rotation, w >= 0
  Matrix6x J;                              ///< 6 x nv, see file comment
  Matrix6x Jdot;                           ///< 6 x nv, d/dt J along qdot

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Pose, J and Jdot at (q, qdot). q, qdot: size nq / nv. No allocation.
void compute_kinematics(const RobotModel& model, KinematicsData& data,
                        const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& qdot);
/// Pose and J only (Jdot untouched). No allocation.
void compute_pose_jacobian(const RobotModel& model, KinematicsData& data,
                           const Eigen::Ref<const Vector>& q);
/// Pose only (J, Jdot untouched). No allocation.
void compute_pose(const RobotModel& model, KinematicsData& data, const Eigen::Ref<const Vector>& q);

/// Yoshikawa manipulability sqrt(det(J J^T)) of the rows `rows` (e.g. 0..2 for
/// position) of J; the product of the singular values. No allocation.
double manipulability(const Matrix6x& J, int first_row = 0, int rows = 6);
/// Smallest singular value of the `rows` x nv block of J starting at first_row
/// (0 when rows > nv: the missing directions are singular). No allocation.
double smallest_singular_value(const Matrix6x& J, int first_row = 0, int rows = 6);

/// World positions (m) of the chain's frames at q, from the base to the ee:
/// the world origin, then every joint frame in chain order, then the ee
/// frame (nv + 2 points). For skeleton pictures and reports; allocates.
std::vector<Vector3> chain_points(const RobotModel& model, const Eigen::Ref<const Vector>& q);

}  // namespace hmpc
