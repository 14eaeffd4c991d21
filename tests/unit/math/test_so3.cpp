// SO(3) maps against their definitions: exp and log inverse to each other
// (also near 0 and near pi), hat against the cross product, and the right
// Jacobians against central finite differences.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "hmpc/math/so3.hpp"

using namespace hmpc;

namespace {
Vector3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vector3(n(rng), n(rng), n(rng)).normalized();
}
}  // namespace

TEST(So3, HatIsTheCrossProduct) {
  std::mt19937 rng(1);
  for (int i = 0; i < 20; ++i) {
    const Vector3 w = 3.0 * random_unit(rng), v = random_unit(rng);
    EXPECT_LT((hat(w) * v - w.cross(v)).norm(), 1e-15);
    EXPECT_EQ(hat(w) + hat(w).transpose(), Matrix3::Zero());
  }
}

TEST(So3, ExpIsARotationAndLogItsInverse) {
  std::mt19937 rng(2);
  const double pi = std::numbers::pi;
  for (const double angle : {0.0, 1e-12, 1e-7, 1e-3, 0.5, 2.0, 3.0, pi - 1e-6, pi - 1e-10}) {
    for (int i = 0; i < 10; ++i) {
      const Vector3 w = angle * random_unit(rng);
      const Matrix3 R = exp3(w);
      EXPECT_LT((R.transpose() * R - Matrix3::Identity()).norm(), 1e-14) << angle;
      EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
      const Vector3 back = log3(R);
      // Near pi the axis is recovered up to the rounding of R's symmetric
      // part; elsewhere to rounding.
      const double tol = angle > 3.0 ? 1e-5 : 1e-12;
      EXPECT_LT((back - w).norm(), tol * std::max(1.0, angle)) << "angle " << angle;
      EXPECT_LT((exp3(back) - R).norm(), 1e-12) << "angle " << angle;
    }
  }
  // The rotation by exactly pi: either sign of the axis is the same rotation.
  const Vector3 a = Vector3(1, 2, 2) / 3.0;
  const Matrix3 R = exp3(pi * a);
  const Vector3 back = log3(R);
  EXPECT_NEAR(back.norm(), pi, 1e-9);
  EXPECT_LT((exp3(back) - R).norm(), 1e-9);
}

TEST(So3, RightJacobianOfExpMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  const double h = 1e-6;
  for (const double angle : {0.0, 1e-4, 0.3, 1.5, 2.8}) {
    const Vector3 w = angle * random_unit(rng);
    const Matrix3 J = jexp3(w);
    const Matrix3 Rinv = exp3(w).transpose();
    for (int c = 0; c < 3; ++c) {
      const Vector3 e = Vector3::Unit(c) * h;
      // exp(w)^T exp(w + dw) = exp(J dw): its log over dw is J's column.
      const Vector3 fd = (log3(Rinv * exp3(w + e)) - log3(Rinv * exp3(w - e))) / (2.0 * h);
      EXPECT_LT((fd - J.col(c)).norm(), 1e-8) << "angle " << angle << " column " << c;
    }
  }
}

TEST(So3, RightJacobianOfLogMatchesFiniteDifferencesAndInvertsExps) {
  std::mt19937 rng(4);
  const double h = 1e-6;
  for (const double angle : {1e-4, 0.3, 1.5, 2.8}) {
    const Vector3 w = angle * random_unit(rng);
    const Matrix3 R = exp3(w);
    const Matrix3 J = jlog3(R);
    for (int c = 0; c < 3; ++c) {
      const Vector3 e = Vector3::Unit(c) * h;
      const Vector3 fd = (log3(R * exp3(e)) - log3(R * exp3(-e))) / (2.0 * h);
      EXPECT_LT((fd - J.col(c)).norm(), 1e-8) << "angle " << angle << " column " << c;
    }
    EXPECT_LT((J * jexp3(w) - Matrix3::Identity()).norm(), 1e-12) << "angle " << angle;
  }
}
