// Joint-space inertia and inverse dynamics through Pinocchio (crba, rnea).
#include "hmpc/robot/dynamics.hpp"

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <string>

#include "robot/robot_impl.hpp"

namespace hmpc {

struct DynamicsData::Impl {
  explicit Impl(const pinocchio::Model& model) : data(model) {}
  pinocchio::Data data;
};

namespace {

void check_size(const RobotModel& model, const Eigen::Ref<const Vector>& x, const char* name) {
  if (x.size() != model.nv())
    throw InputError(
        "", name,
        "size " + std::to_string(x.size()) + ", expected nv = " + std::to_string(model.nv()));
}

void check_data(const RobotModel& model, const DynamicsData& data) {
  if (data.nv() != model.nv())
    throw InputError("", "data",
                     "DynamicsData of size " + std::to_string(data.nv()) +
                         " used with a model of nv = " + std::to_string(model.nv()));
}

}  // namespace

DynamicsData::DynamicsData(const RobotModel& model)
    : M(Matrix::Zero(model.nv(), model.nv())),
      tau(Vector::Zero(model.nv())),
      impl_(std::make_unique<Impl>(model.impl().model)) {}
DynamicsData::~DynamicsData() = default;
DynamicsData::DynamicsData(DynamicsData&&) noexcept = default;
DynamicsData& DynamicsData::operator=(DynamicsData&&) noexcept = default;

const Matrix& mass_matrix(const RobotModel& model, DynamicsData& data,
                          const Eigen::Ref<const Vector>& q) {
  check_data(model, data);
  check_size(model, q, "q");
  pinocchio::Data& d = data.impl().data;
  pinocchio::crba(model.impl().model, d, q);
  // crba fills the upper triangle.
  data.M.triangularView<Eigen::Upper>() = d.M;
  data.M.triangularView<Eigen::StrictlyLower>() = d.M.transpose();
  return data.M;
}

const Vector& inverse_dynamics(const RobotModel& model, DynamicsData& data,
                               const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                               const Eigen::Ref<const Vector>& a) {
  check_data(model, data);
  check_size(model, q, "q");
  check_size(model, v, "v");
  check_size(model, a, "a");
  pinocchio::Data& d = data.impl().data;
  pinocchio::rnea(model.impl().model, d, q, v, a);
  data.tau = d.tau;
  return data.tau;
}

Vector effort_limits(const RobotModel& model) { return model.impl().model.upperEffortLimit; }

}  // namespace hmpc
