#pragma once
/// \file common.hpp
/// Names shared by every layer of hmpc: Eigen aliases and the input-error type.
///
/// Conventions used everywhere:
///  - `nq`, `nv`: joint position / velocity dimension (equal for the revolute
///    serial arms hmpc controls); `N`: a prediction horizon in steps.
///  - `oMee`: end-effector pose in the world frame; positions in metres,
///    angles in radians, time in seconds.
///  - Task directions are ordered [x, y, z, rx, ry, rz]: linear first.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

namespace hmpc {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Matrix6x = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix3 = Eigen::Matrix3d;

/// Misuse at an API boundary: a bad file, a bad field, wrong sizes.
/// `what()` reads "FILE:LINE: FIELD: MESSAGE" (line omitted when unknown);
/// the CLI prints it and exits with status 2.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string field, std::string message, int line = -1);
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }
  int line() const { return line_; }  ///< 1-based, -1 when unknown

 private:
  std::string file_, field_, message_;
  int line_;
};

}  // namespace hmpc
