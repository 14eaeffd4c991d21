// SO(3) maps on Pinocchio's implementations: one set of numbers for the
// controller's targets, the kinematics and the task references.
#include "hmpc/math/so3.hpp"

#include <pinocchio/spatial/explog.hpp>
#include <pinocchio/spatial/skew.hpp>

namespace hmpc {

Matrix3 hat(const Vector3& w) {
  Matrix3 W;
  pinocchio::skew(w, W);
  return W;
}

Matrix3 exp3(const Vector3& w) { return pinocchio::exp3(w); }

Vector3 log3(const Matrix3& R) { return pinocchio::log3(R); }

Matrix3 jexp3(const Vector3& w) {
  Matrix3 J;
  pinocchio::Jexp3(w, J);
  return J;
}

Matrix3 jlog3(const Matrix3& R) {
  Matrix3 J;
  pinocchio::Jlog3(R, J);
  return J;
}

}  // namespace hmpc
