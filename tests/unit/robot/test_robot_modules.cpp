// Module geometry against the reference tables, and the generated URDF
// (parsed by Pinocchio) against the independent module-product kinematics.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "hmpc/io/robot_file.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/robot/modules.hpp"
#include "unit/robot/robot_test_util.hpp"

namespace hmpc {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Module make(ModuleType t, double twist = 0, double length = 0, double angle = 45) {
  Module m;
  m.type = t;
  m.twist_deg = twist;
  m.length = length;
  m.angle_deg = angle;
  return m;
}

Eigen::Isometry3d table(std::initializer_list<double> rows12) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  auto it = rows12.begin();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c, ++it) (c < 3 ? T.linear()(r, c) : T.translation()(r)) = *it;
  return T;
}

void expect_near(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B, double tol,
                 const std::string& what) {
  EXPECT_LT((A.translation() - B.translation()).norm(), tol) << what;
  EXPECT_LT((A.linear() - B.linear()).norm(), tol) << what;
}

TEST(Modules, YawIsAStraightJointOfTheReferenceLength) {
  const Module yaw = make(ModuleType::Yaw);
  for (double q : {0.0, 0.7, -2.0}) {
    const Eigen::Isometry3d T = module_transform(yaw, q);
    EXPECT_LT((T.translation() - Vector3(0, 0, 0.22316 + 0.02184)).norm(), 1e-15);
    EXPECT_LT((T.linear() - Eigen::AngleAxisd(q, Vector3::UnitZ()).toRotationMatrix()).norm(),
              1e-15);
  }
  EXPECT_NEAR(module_joint_frame(yaw).translation().z(), 0.22316, 1e-15);
}

TEST(Modules, ElbowAtZeroIsTheProductOfTheReferenceTables) {
  const Eigen::Isometry3d joint = table({1, 0, 0, 0, 0, 0, 1, 0.13666, 0, -1, 0, 0.0875});
  const Eigen::Isometry3d out = table({-1, 0, 0, 0, 0, 0, -1, -0.0875, 0, -1, 0, 0.0195});
  const Module elbow = make(ModuleType::Elbow);
  expect_near(module_joint_frame(elbow), joint, 1e-15, "joint frame");
  expect_near(module_transform(elbow, 0.0), joint * out, 1e-15, "q = 0");
  // The joint axis is perpendicular to the incoming chain (z of the input).
  EXPECT_NEAR(module_joint_frame(elbow).linear().col(2).dot(Vector3::UnitZ()), 0.0, 1e-15);
  // Rotating the joint moves the output on a circle about that axis.
  const Vector3 axis_point = joint.translation(), axis = joint.linear().col(2);
  auto radius = [&](double q) {
    const Vector3 d = module_transform(elbow, q).translation() - axis_point;
    return (d - d.dot(axis) * axis).norm();
  };
  for (double q : {0.3, 1.2, -2.5}) EXPECT_NEAR(radius(q), radius(0.0), 1e-12);
  EXPECT_NEAR(radius(0.0), 0.0875, 1e-12);
}

TEST(Modules, Bend45IsTheElbow45Table) {
  const Eigen::Isometry3d ref =
      table({0.707107, 0, -0.707107, -0.0535, 0, 1, 0, 0, 0.707107, 0, 0.707107, 0.1745});
  expect_near(module_transform(make(ModuleType::Bend), 0.0), ref, 2e-6, "bend 45");
  // Other angles: the output axis is the input axis turned by the angle about y.
  for (double a : {0.0, 30.0, 90.0, -60.0}) {
    const Eigen::Isometry3d T = module_transform(make(ModuleType::Bend, 0, 0, a), 0.0);
    EXPECT_NEAR(T.linear().col(2).dot(Vector3::UnitZ()), std::cos(a * kDeg), 1e-12);
    EXPECT_NEAR(T.linear().col(1).dot(Vector3::UnitY()), 1.0, 1e-12);
  }
}

TEST(Modules, LinkEndEffectorAndTwist) {
  const Eigen::Isometry3d link = module_transform(make(ModuleType::Link, 0, 0.3), 0.0);
  EXPECT_LT((link.translation() - Vector3(0, 0, 0.3)).norm(), 1e-15);
  EXPECT_LT((link.linear() - Matrix3::Identity()).norm(), 1e-15);
  const Eigen::Isometry3d ee = module_transform(make(ModuleType::EndEffector, 0, 0.189), 0.0);
  EXPECT_LT((ee.translation() - Vector3(0, 0, 0.189)).norm(), 1e-15);
  // twist = rotation about the chain axis at the input, for every module type.
  Eigen::Isometry3d Rz = Eigen::Isometry3d::Identity();
  Rz.linear() = Eigen::AngleAxisd(37 * kDeg, Vector3::UnitZ()).toRotationMatrix();
  for (ModuleType t : {ModuleType::Yaw, ModuleType::Elbow, ModuleType::Link, ModuleType::Bend,
                       ModuleType::EndEffector}) {
    expect_near(module_transform(make(t, 37, 0.2), 0.4),
                Rz * module_transform(make(t, 0, 0.2), 0.4), 1e-14, to_string(t));
  }
}

TEST(Modules, ChainFkChecksTheNumberOfAngles) {
  const std::vector<Module> ms = {make(ModuleType::Yaw), make(ModuleType::Elbow)};
  EXPECT_THROW(chain_forward_kinematics(ms, Vector::Zero(1)), InputError);
  EXPECT_THROW(chain_forward_kinematics(ms, Vector::Zero(3)), InputError);
  EXPECT_NO_THROW(chain_forward_kinematics(ms, Vector::Zero(2)));
}

// Pinocchio's FK of the generated URDF == the product of module transforms.
void expect_urdf_matches_chain(const RobotModel& model, const std::vector<Module>& modules,
                               std::mt19937& gen, const std::string& what) {
  KinematicsData data(model);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector q = test::random_q(model, gen);
    compute_pose(model, data, q);
    const Eigen::Isometry3d T = chain_forward_kinematics(modules, q);
    EXPECT_LT((data.p - T.translation()).norm(), 1e-12) << what;
    EXPECT_LT((data.R - T.linear()).norm(), 1e-12) << what;
  }
}

class ModularRobot : public ::testing::TestWithParam<std::string> {};

TEST_P(ModularRobot, GeneratedUrdfMatchesModuleProductFk) {
  const RobotModel model = load_robot(test::robot_file(GetParam()));
  const auto& modules = model.description().modules;
  ASSERT_FALSE(modules.empty());
  int active = 0;
  for (const auto& m : modules) active += m.is_active();
  EXPECT_EQ(model.nv(), active);
  EXPECT_EQ(model.nq(), model.nv());
  EXPECT_TRUE(model.locked_joints().empty());
  EXPECT_EQ(model.ee_frame(), "ee_link");
  EXPECT_EQ(model.joint_names().front(), "joint_1");
  std::mt19937 gen(42);
  expect_urdf_matches_chain(model, modules, gen, GetParam());
  // Paper limits.
  EXPECT_DOUBLE_EQ(model.limits().q_max.maxCoeff(), 2.75);
  EXPECT_DOUBLE_EQ(model.limits().q_min.minCoeff(), -2.75);
  EXPECT_DOUBLE_EQ(model.limits().v_max.minCoeff(), 2.0);
  EXPECT_DOUBLE_EQ(model.limits().a_max.minCoeff(), 0.5);
  // reach bounds the distance from the first joint to the ee at any q.
  KinematicsData data(model);
  const Vector3 first_joint =
      module_joint_frame(modules.front()).translation();  // first module is active in A-E
  for (int trial = 0; trial < 50; ++trial) {
    compute_pose(model, data, test::random_q(model, gen));
    EXPECT_LE((data.p - first_joint).norm(), model.reach() + 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, ModularRobot, ::testing::ValuesIn(test::modular_robots()));

TEST(ModularRobot, RandomChainsWithTwistsAndBendsMatch) {
  std::mt19937 gen(2024);
  std::uniform_int_distribution<int> type(0, 3);
  std::uniform_real_distribution<double> u(0, 1);
  const double twists[] = {0, 90, -90, 180, 33};
  const double bends[] = {45, 90, -90, 30, 0};  // +-90: pitch +-90 deg rpy (gimbal lock)
  for (int arm = 0; arm < 20; ++arm) {
    std::vector<Module> ms;
    const int n = 3 + arm % 5;
    for (int i = 0; i < n; ++i) {
      Module m = make(static_cast<ModuleType>(type(gen)), twists[(arm + i) % 5]);
      if (m.type == ModuleType::Link) m.length = 0.05 + 0.4 * u(gen);
      if (m.type == ModuleType::Bend) m.angle_deg = bends[(arm * 3 + i) % 5];
      ms.push_back(m);
    }
    ms.insert(ms.begin(), make(ModuleType::Elbow, 90));  // at least one joint
    if (arm % 2) ms.push_back(make(ModuleType::EndEffector, 45, 0.1 + 0.2 * u(gen)));
    int active = 0;
    for (const auto& m : ms) active += m.is_active();
    const RobotModel model(describe_modular_robot("random", ms, Vector::Zero(active)));
    ASSERT_EQ(model.nv(), active);
    expect_urdf_matches_chain(model, ms, gen, "random arm " + std::to_string(arm));
  }
}

TEST(ModularRobot, UrdfTextHasJointsLimitsAndEeLink) {
  const std::vector<Module> ms = {make(ModuleType::Yaw), make(ModuleType::Elbow),
                                  make(ModuleType::EndEffector, 0, 0.189)};
  const std::string xml = modules_to_urdf("two", ms, 1.5, 0.7);
  EXPECT_NE(xml.find("<joint name=\"joint_1\" type=\"revolute\">"), std::string::npos);
  EXPECT_NE(xml.find("<joint name=\"joint_2\" type=\"revolute\">"), std::string::npos);
  EXPECT_EQ(xml.find("joint_3"), std::string::npos);
  EXPECT_NE(xml.find("<link name=\"ee_link\">"), std::string::npos);
  EXPECT_NE(xml.find("lower=\"-1.5\" upper=\"1.5\" velocity=\"0.69999999999999996\""),
            std::string::npos);
  EXPECT_NE(xml.find("<mass value=\"3.5870000000000002\"/>"), std::string::npos);
  // end_effector anywhere but last is refused.
  const std::vector<Module> bad = {make(ModuleType::EndEffector, 0, 0.1), make(ModuleType::Yaw)};
  EXPECT_THROW(modules_to_urdf("bad", bad, 1, 1), InputError);
}

}  // namespace
}  // namespace hmpc
