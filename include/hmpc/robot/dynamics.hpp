#pragma once
/// \file dynamics.hpp
/// Rigid-body dynamics of a RobotModel: the joint-space inertia matrix and
/// inverse dynamics of its URDF's masses and inertias (the controller's
/// nominal model: no rotor inertia, friction or damping), for a joint layer's
/// feed-forward and gains. Pinocchio stays behind this header.
///
/// Units: q rad (m for a prismatic joint), v rad/s, a rad/s^2, torques N m
/// (N), inertia kg m^2. Gravity -9.81 m/s^2 along world z. Sizes: nq = nv =
/// model.nv().
#include <memory>

#include "hmpc/common.hpp"
#include "hmpc/robot/robot_model.hpp"

namespace hmpc {

/// Workspace of dynamics evaluations: sized from the model at construction
/// (which allocates), then written by mass_matrix() / inverse_dynamics()
/// without heap allocation. Use one per thread; it holds no reference to the
/// model (pass the one it was built from).
class DynamicsData {
 public:
  explicit DynamicsData(const RobotModel& model);
  ~DynamicsData();
  DynamicsData(DynamicsData&&) noexcept;
  DynamicsData& operator=(DynamicsData&&) noexcept;

  int nv() const noexcept { return static_cast<int>(tau.size()); }

  /// nv x nv, symmetric (both triangles filled): M(q) of the last mass_matrix().
  Matrix M;
  /// size nv: the torque of the last inverse_dynamics(), N m.
  Vector tau;

  struct Impl;
  Impl& impl() noexcept { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Joint-space inertia matrix M(q) (kg m^2), into data.M and returned.
/// q: size nv. No allocation; InputError naming `q` on a wrong size.
const Matrix& mass_matrix(const RobotModel& model, DynamicsData& data,
                          const Eigen::Ref<const Vector>& q);

/// Inverse dynamics tau = M(q) a + C(q, v) v + g(q) (N m), into data.tau and
/// returned: the joint torques that give the model acceleration a at (q, v)
/// under gravity. a = 0 gives the bias torques (Coriolis, centrifugal and
/// gravity), a = v = 0 the gravity torques. Sizes nv. No allocation;
/// InputError naming `q`, `v` or `a` on a wrong size.
const Vector& inverse_dynamics(const RobotModel& model, DynamicsData& data,
                               const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                               const Eigen::Ref<const Vector>& a);

/// The joints' effort limits from the URDF (or the robot file's
/// `limits.effort`), N m (N for a prismatic joint), size nv; 0 where none
/// was given. Allocates (setup only).
Vector effort_limits(const RobotModel& model);

}  // namespace hmpc
