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
#include <string_view>

// One Eigen memory model for hmpc, the Pinocchio wheel and the code that
// includes this header: 16-byte alignment and plain malloc (the public
// definitions of the hmpc CMake target). Built with AVX (-mavx,
// -march=native), Eigen assumes 32-byte-aligned blocks that malloc does not
// give, and objects handed across crash (docs/install.md, "Eigen's
// alignment").
static_assert(EIGEN_MAX_ALIGN_BYTES == 16 && EIGEN_DEFAULT_ALIGN_BYTES == 16,
              "hmpc: Eigen must be configured for 16-byte alignment here: define "
              "EIGEN_MAX_ALIGN_BYTES=16 and EIGEN_MALLOC_ALREADY_ALIGNED=1 (link hmpc::hmpc in "
              "CMake) and build this unit without AVX (no -mavx / -march=native)");
#if !defined(EIGEN_MALLOC_ALREADY_ALIGNED) || !EIGEN_MALLOC_ALREADY_ALIGNED
#error \
    "hmpc: define EIGEN_MALLOC_ALREADY_ALIGNED=1 (the hmpc::hmpc target does): hmpc and Pinocchio allocate Eigen's memory with plain malloc"
#endif

namespace hmpc {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Matrix6x = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix3 = Eigen::Matrix3d;

/// `text` on one line: a newline, tab or carriage return becomes \n, \t,
/// \r, any other control byte \xNN (a path or a library's message that
/// holds one cannot split an error line).
std::string one_line(std::string_view text);
/// A number as every message writes it: printf's %g (6 significant digits,
/// an exponent when large or small: 1e+308, not 309 digits).
std::string number_text(double x);

/// Misuse at an API boundary: a bad file, a bad field, wrong sizes.
/// `what()` reads "FILE:LINE: FIELD: MESSAGE" (line omitted when unknown),
/// on one line (one_line() of each part); the CLI prints it and exits with
/// status 2.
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
