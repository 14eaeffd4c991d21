// Kinematics proofs: J and Jdot against finite differences of the forward
// kinematics for every shipped robot, singular values against Eigen's SVD,
// the exp/log maps, and the shipped homes (non-singular, spiral reachable).
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>

#include "hmpc/io/robot_file.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "unit/robot/robot_test_util.hpp"

namespace hmpc {
namespace {

using test::random_q;
using test::robot_file;

class ShippedRobot : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedRobot, JacobianMatchesCentralDifferencesOfFk) {
  const RobotModel model = load_robot(robot_file(GetParam()));
  KinematicsData data(model), probe(model);
  std::mt19937 gen(1234);
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector q = random_q(model, gen);
    compute_pose_jacobian(model, data, q);
    ASSERT_EQ(data.J.cols(), model.nv());
    for (int i = 0; i < model.nv(); ++i) {
      Vector qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      compute_pose(model, probe, qp);
      const Vector3 pp = probe.p;
      const Matrix3 Rp = probe.R;
      compute_pose(model, probe, qm);
      const Vector3 v_fd = (pp - probe.p) / (2 * h);
      const Vector3 w_fd = log3(Rp * probe.R.transpose()) / (2 * h);
      EXPECT_LT((data.J.col(i).head<3>() - v_fd).norm(), 1e-6)
          << GetParam() << " joint " << i << " trial " << trial;
      EXPECT_LT((data.J.col(i).tail<3>() - w_fd).norm(), 1e-6)
          << GetParam() << " joint " << i << " trial " << trial;
    }
  }
}

TEST_P(ShippedRobot, JdotMatchesDifferencesOfJAlongQdot) {
  const RobotModel model = load_robot(robot_file(GetParam()));
  KinematicsData data(model), probe(model);
  std::mt19937 gen(99);
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector q = random_q(model, gen);
    Vector qdot(model.nv());
    for (int i = 0; i < model.nv(); ++i) qdot(i) = std::uniform_real_distribution<>(-2, 2)(gen);
    compute_kinematics(model, data, q, qdot);
    compute_pose_jacobian(model, probe, q + h * qdot);
    const Matrix6x Jp = probe.J;
    compute_pose_jacobian(model, probe, q - h * qdot);
    const Matrix6x Jdot_fd = (Jp - probe.J) / (2 * h);
    EXPECT_LT((data.Jdot - Jdot_fd).norm(), 1e-5 * (1 + Jdot_fd.norm())) << GetParam();
    EXPECT_GT(data.Jdot.norm(), 1e-3) << "Jdot vanished: the comparison would be empty";
    // The three entry points agree on what they share.
    compute_pose_jacobian(model, probe, q);
    EXPECT_LT((probe.J - data.J).norm(), 1e-12);
    EXPECT_LT((probe.p - data.p).norm(), 1e-12);
  }
}

TEST_P(ShippedRobot, QuaternionMatchesRotationWithNonNegativeW) {
  const RobotModel model = load_robot(robot_file(GetParam()));
  KinematicsData data(model);
  std::mt19937 gen(7);
  for (int trial = 0; trial < 20; ++trial) {
    compute_pose(model, data, random_q(model, gen));
    EXPECT_GE(data.quat.w(), 0.0);
    EXPECT_NEAR(data.quat.norm(), 1.0, 1e-12);
    EXPECT_LT((data.quat.toRotationMatrix() - data.R).norm(), 1e-12);
    EXPECT_LT((data.R.transpose() * data.R - Matrix3::Identity()).norm(), 1e-12);
  }
}

TEST_P(ShippedRobot, HomeIsNonSingular) {
  const RobotModel model = load_robot(robot_file(GetParam()));
  KinematicsData data(model);
  compute_pose_jacobian(model, data, model.home());
  EXPECT_GT(smallest_singular_value(data.J, 0, 3), 0.1) << GetParam();
  if (model.nv() >= 6) {
    EXPECT_GT(smallest_singular_value(data.J, 0, 6), 0.05) << GetParam();
  }
  EXPECT_GT(manipulability(data.J, 0, 3), 1e-3) << GetParam();
}

TEST_P(ShippedRobot, WrongSizesThrow) {
  const RobotModel model = load_robot(robot_file(GetParam()));
  KinematicsData data(model);
  EXPECT_THROW(compute_pose(model, data, Vector::Zero(model.nq() + 1)), InputError);
  EXPECT_THROW(compute_kinematics(model, data, model.home(), Vector::Zero(model.nv() - 1)),
               InputError);
}

INSTANTIATE_TEST_SUITE_P(Robots, ShippedRobot, ::testing::ValuesIn(test::shipped_robots()));

// The default evaluation task is a spiral (radius 0.08 m, 2 turns, pitch
// 0.04 m about world z) starting at the ee home position. Whatever side of the
// start its centre lies on, every morphology must be able to follow it:
// damped least-squares IK inside the joint limits reaches each point.
class Morphology : public ::testing::TestWithParam<std::string> {};

TEST_P(Morphology, SpiralAroundHomeIsReachable) {
  const RobotModel model = load_robot(robot_file(GetParam()));
  KinematicsData data(model);
  compute_pose(model, data, model.home());
  const Vector3 p0 = data.p;
  EXPECT_GT(p0.norm(), 0.3);
  const double r = 0.08, pitch = 0.04, turns = 2;
  const auto& L = model.limits();
  const Vector3 sides[4] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
  for (const Vector3& side : sides) {
    Vector q = model.home();
    const Vector3 centre = p0 + r * side;
    const double phase = std::atan2(-side.y(), -side.x());
    double worst = 0;
    for (int k = 0; k <= 200; ++k) {
      const double th = 2 * M_PI * turns * k / 200;
      const Vector3 target = centre + Vector3(r * std::cos(th + phase), r * std::sin(th + phase),
                                              pitch * th / (2 * M_PI));
      for (int it = 0; it < 50; ++it) {
        compute_pose_jacobian(model, data, q);
        const Vector3 e = target - data.p;
        if (e.norm() < 1e-7) break;
        const Eigen::MatrixXd Jp = data.J.topRows(3);
        const Matrix3 A = Jp * Jp.transpose() + 1e-6 * Matrix3::Identity();
        q += Jp.transpose() * A.ldlt().solve(e);
        q = q.cwiseMax(L.q_min).cwiseMin(L.q_max);
      }
      compute_pose(model, data, q);
      worst = std::max(worst, (target - data.p).norm());
    }
    EXPECT_LT(worst, 1e-4) << GetParam() << " centre side " << side.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, Morphology, ::testing::ValuesIn(test::modular_robots()));

TEST(SingularValues, MatchJacobiSvd) {
  std::mt19937 gen(5);
  std::normal_distribution<double> nd;
  for (int n = 1; n <= 8; ++n) {
    Matrix6x J(6, n);
    for (int trial = 0; trial < 5; ++trial) {
      for (int i = 0; i < J.size(); ++i) J.data()[i] = nd(gen);
      for (const auto& [first, rows] : {std::pair{0, 6}, {0, 3}, {3, 3}, {1, 4}}) {
        const Matrix B = J.middleRows(first, rows);
        const Eigen::JacobiSVD<Matrix> svd(B);
        const auto s = svd.singularValues();
        const double prod = s.prod(), smin = s(s.size() - 1);
        if (rows > n) {
          EXPECT_EQ(manipulability(J, first, rows), 0.0);
          EXPECT_EQ(smallest_singular_value(J, first, rows), 0.0);
        } else {
          EXPECT_NEAR(manipulability(J, first, rows), prod, 1e-9 * (1 + prod));
          EXPECT_NEAR(smallest_singular_value(J, first, rows), smin, 1e-7 * (1 + s(0)));
        }
      }
    }
  }
  // A rank-deficient J: a repeated column gives sigma_min 0 for square blocks.
  Matrix6x J(6, 3);
  J.col(0) << 1, 2, 3, 0, 0, 0;
  J.col(1) = J.col(0);
  J.col(2) << 0, 1, 0, 0, 0, 0;
  EXPECT_NEAR(smallest_singular_value(J, 0, 3), 0.0, 1e-7);
  EXPECT_NEAR(manipulability(J, 0, 3), 0.0, 1e-7);
  EXPECT_THROW(manipulability(J, 4, 3), InputError);
}

TEST(ExpLog, RoundTripAndAgreeWithAngleAxis) {
  std::mt19937 gen(3);
  std::normal_distribution<double> nd;
  for (int trial = 0; trial < 200; ++trial) {
    Vector3 axis(nd(gen), nd(gen), nd(gen));
    axis.normalize();
    const double angle = std::uniform_real_distribution<>(0, M_PI - 1e-3)(gen);
    const Vector3 w = angle * axis;
    const Matrix3 R = exp3(w);
    EXPECT_LT((R - Eigen::AngleAxisd(angle, axis).toRotationMatrix()).norm(), 1e-12);
    EXPECT_LT((log3(R) - w).norm(), 1e-9);
  }
  // Near and at pi (axis sign ambiguous there: compare rotations).
  for (double eps : {1e-4, 1e-7, 1e-10, 0.0}) {
    const Vector3 axis = Vector3(1, -2, 0.5).normalized();
    const Matrix3 R = Eigen::AngleAxisd(M_PI - eps, axis).toRotationMatrix();
    const Vector3 w = log3(R);
    EXPECT_NEAR(w.norm(), M_PI - eps, 1e-6);
    EXPECT_LT((exp3(w) - R).norm(), 1e-9) << eps;
  }
  EXPECT_LT(log3(Matrix3::Identity()).norm(), 1e-15);
  EXPECT_LT((log3(exp3(Vector3(1e-9, 0, 0))) - Vector3(1e-9, 0, 0)).norm(), 1e-18);
}

}  // namespace
}  // namespace hmpc
