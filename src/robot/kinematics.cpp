// Pose, Jacobian and its time derivative through Pinocchio; singular values
// through a fixed-capacity eigen-decomposition (no heap allocation).
#include "hmpc/robot/kinematics.hpp"

#include <Eigen/Eigenvalues>
#include <cassert>
#include <cmath>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/spatial.hpp>

#include "robot/robot_impl.hpp"

namespace hmpc {
namespace {

void read_pose(const pinocchio::Model& model, pinocchio::Data& data, pinocchio::FrameIndex ee,
               KinematicsData& out) {
  const pinocchio::SE3& oMf = pinocchio::updateFramePlacement(model, data, ee);
  out.p = oMf.translation();
  out.R = oMf.rotation();
  out.quat = Eigen::Quaterniond(out.R);
  out.quat.normalize();
  if (out.quat.w() < 0) out.quat.coeffs() = -out.quat.coeffs();
}

void check_sizes(const RobotModel& model, const KinematicsData& data,
                 const Eigen::Ref<const Vector>& q) {
  if (q.size() != model.nq())
    throw InputError(
        "", "q",
        "size " + std::to_string(q.size()) + ", expected nq = " + std::to_string(model.nq()));
  assert(data.J.cols() == model.nv() && "KinematicsData built for another model");
  (void)data;
}

// Fixed-capacity (6 x 6) storage: lives on the stack, never allocates.
using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;

// Eigenvalues (ascending) of the Gram matrix B B^T of the selected rows of J.
Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> gram_eigenvalues(const Matrix6x& J, int first_row,
                                                                   int rows) {
  if (first_row < 0 || rows < 1 || first_row + rows > 6)
    throw InputError("", "rows",
                     "row block [" + std::to_string(first_row) + ", " +
                         std::to_string(first_row + rows) + ") is not inside 0..6");
  const auto B = J.middleRows(first_row, rows);
  SmallMatrix G(rows, rows);
  G.noalias() = B.lazyProduct(B.transpose());  // coefficient-wise: no GEMM workspace
  Eigen::SelfAdjointEigenSolver<SmallMatrix> es;
  es.compute(G, Eigen::EigenvaluesOnly);
  return es.eigenvalues();
}

}  // namespace

KinematicsData::KinematicsData(const RobotModel& model)
    : J(Matrix6x::Zero(6, model.nv())),
      Jdot(Matrix6x::Zero(6, model.nv())),
      impl_(std::make_unique<Impl>(model.impl().model)) {
  compute_pose(model, *this, model.home());
}
KinematicsData::~KinematicsData() = default;
KinematicsData::KinematicsData(KinematicsData&&) noexcept = default;
KinematicsData& KinematicsData::operator=(KinematicsData&&) noexcept = default;

void compute_kinematics(const RobotModel& model, KinematicsData& data,
                        const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& qdot) {
  check_sizes(model, data, q);
  if (qdot.size() != model.nv())
    throw InputError(
        "", "qdot",
        "size " + std::to_string(qdot.size()) + ", expected nv = " + std::to_string(model.nv()));
  const auto& m = model.impl();
  pinocchio::Data& d = data.impl().data;
  // Forward kinematics, joint Jacobians and their time variation in one pass.
  pinocchio::computeJointJacobiansTimeVariation(m.model, d, q, qdot);
  read_pose(m.model, d, m.ee_frame_id, data);
  // Columns outside the ee's support would be left untouched: zero them.
  data.J.setZero();
  data.Jdot.setZero();
  pinocchio::getFrameJacobian(m.model, d, m.ee_frame_id, pinocchio::LOCAL_WORLD_ALIGNED, data.J);
  pinocchio::getFrameJacobianTimeVariation(m.model, d, m.ee_frame_id,
                                           pinocchio::LOCAL_WORLD_ALIGNED, data.Jdot);
}

void compute_pose_jacobian(const RobotModel& model, KinematicsData& data,
                           const Eigen::Ref<const Vector>& q) {
  check_sizes(model, data, q);
  const auto& m = model.impl();
  pinocchio::Data& d = data.impl().data;
  pinocchio::computeJointJacobians(m.model, d, q);
  read_pose(m.model, d, m.ee_frame_id, data);
  data.J.setZero();
  pinocchio::getFrameJacobian(m.model, d, m.ee_frame_id, pinocchio::LOCAL_WORLD_ALIGNED, data.J);
}

void compute_pose(const RobotModel& model, KinematicsData& data,
                  const Eigen::Ref<const Vector>& q) {
  check_sizes(model, data, q);
  const auto& m = model.impl();
  pinocchio::Data& d = data.impl().data;
  pinocchio::forwardKinematics(m.model, d, q);
  read_pose(m.model, d, m.ee_frame_id, data);
}

double manipulability(const Matrix6x& J, int first_row, int rows) {
  const auto ev = gram_eigenvalues(J, first_row, rows);
  if (rows > J.cols()) return 0.0;  // fewer joints than directions: rank deficient
  double det = 1.0;
  for (int i = 0; i < ev.size(); ++i) det *= std::max(ev(i), 0.0);
  return std::sqrt(det);
}

double smallest_singular_value(const Matrix6x& J, int first_row, int rows) {
  const auto ev = gram_eigenvalues(J, first_row, rows);
  if (rows > J.cols()) return 0.0;
  return std::sqrt(std::max(ev(0), 0.0));
}

std::vector<Vector3> chain_points(const RobotModel& model, const Eigen::Ref<const Vector>& q) {
  const auto& impl = model.impl();
  pinocchio::Data data(impl.model);
  KinematicsData dummy(model);
  check_sizes(model, dummy, q);
  pinocchio::forwardKinematics(impl.model, data, q);
  std::vector<Vector3> points = {Vector3::Zero()};
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(impl.model.njoints); ++j)
    points.push_back(data.oMi[j].translation());
  points.push_back(pinocchio::updateFramePlacement(impl.model, data, impl.ee_frame_id).translation());
  return points;
}

}  // namespace hmpc
