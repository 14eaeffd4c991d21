#pragma once
/// \file so3.hpp
/// SO(3): the hat map, exp, log and their right Jacobians, for every layer
/// (robot, task, control). Rotation vectors are in rad, expressed in the
/// frame the caller states; none of these functions allocates.
///
/// Right Jacobians (the convention of Pinocchio's Jexp3 / Jlog3):
///   exp(w + dw) = exp(w) exp(jexp3(w) dw) + O(|dw|^2)
///   log(R exp(dw)) = log(R) + jlog3(R) dw + O(|dw|^2)
/// and jlog3(exp(w)) = jexp3(w)^{-1} for |w| < pi.
#include "hmpc/common.hpp"

namespace hmpc {

/// [w]x: the 3 x 3 skew-symmetric matrix with [w]x v = w x v.
Matrix3 hat(const Vector3& w);
/// exp([w]x), Rodrigues (a series for |w| near 0). w: rotation vector, rad.
Matrix3 exp3(const Vector3& w);
/// log(R)^vee: rotation vector of R, rad, |result| in [0, pi]; robust near pi
/// (the axis then comes from the symmetric part). R must be a rotation.
Vector3 log3(const Matrix3& R);
/// Right Jacobian of exp3 at w (3 x 3, see the file comment).
Matrix3 jexp3(const Vector3& w);
/// Right Jacobian of log3 at R (3 x 3, see the file comment); for the angle
/// of R below pi.
Matrix3 jlog3(const Matrix3& R);

}  // namespace hmpc
