// Robot YAML loading: both forms, package:// resolution, URDF limits,
// locked off-chain joints, continuous joints, and every bad input's error.
#include <gtest/gtest.h>

#include <cstdlib>

#include "hmpc/io/robot_file.hpp"
#include "hmpc/log.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/sim/plant.hpp"
#include "unit/robot/robot_test_util.hpp"

namespace hmpc {
namespace {

std::string fixture(const std::string& name) {
  return test::source_path("tests/data/robot/" + name);
}

TEST(RobotLoader, Ur5LoadsFromTheInstalledPackage) {
  const RobotModel ur5 = load_robot(test::robot_file("ur5"));
  EXPECT_EQ(ur5.name(), "ur5");
  EXPECT_EQ(ur5.nq(), 6);
  EXPECT_EQ(ur5.nv(), 6);
  EXPECT_EQ(ur5.ee_frame(), "tool0");
  EXPECT_TRUE(ur5.locked_joints().empty());
  const std::vector<std::string> names = {"shoulder_pan_joint", "shoulder_lift_joint",
                                          "elbow_joint",        "wrist_1_joint",
                                          "wrist_2_joint",      "wrist_3_joint"};
  EXPECT_EQ(ur5.joint_names(), names);
  EXPECT_TRUE(ur5.description().urdf_path.is_absolute());
  EXPECT_NE(ur5.description().urdf_path.string().find("ur_description/urdf/ur5_robot.urdf"),
            std::string::npos);
  // The YAML overrides the URDF's +-2 pi / 3.15 rad/s.
  EXPECT_DOUBLE_EQ(ur5.limits().q_max(0), 2.75);
  EXPECT_DOUBLE_EQ(ur5.limits().q_min(0), -2.75);
  EXPECT_DOUBLE_EQ(ur5.limits().v_max(5), 2.0);
  EXPECT_DOUBLE_EQ(ur5.limits().a_max(5), 0.5);
  EXPECT_GT(ur5.reach(), 0.8);
  EXPECT_LT(ur5.reach(), 1.3);
}

TEST(RobotLoader, PandaLocksItsFingersAndKeepsUrdfPositionLimits) {
  const RobotModel panda = load_robot(test::robot_file("panda"));
  EXPECT_EQ(panda.nq(), 7);
  EXPECT_EQ(panda.nv(), 7);
  EXPECT_EQ(panda.ee_frame(), "panda_hand");
  const std::vector<std::string> locked = {"panda_finger_joint1", "panda_finger_joint2"};
  EXPECT_EQ(panda.locked_joints(), locked);
  EXPECT_EQ(panda.joint_names().front(), "panda_joint1");
  EXPECT_EQ(panda.joint_names().back(), "panda_joint7");
  EXPECT_NEAR(panda.limits().q_min(3), -3.0718, 1e-12);
  EXPECT_NEAR(panda.limits().q_max(3), -0.0698, 1e-12);
  EXPECT_NEAR(panda.limits().q_max(5), 3.7525, 1e-12);
  EXPECT_DOUBLE_EQ(panda.limits().v_max(0), 2.0);  // YAML override of 2.175
  // The hand sits 0.107 + 0 m past joint 7 (link8) and is rotated -45 deg.
  KinematicsData data(panda);
  compute_pose(panda, data, Vector::Zero(7));
  EXPECT_NEAR(data.p.z(), 0.333 + 0.316 + 0.384 - 0.107, 1e-9);
  EXPECT_NEAR(data.p.x(), 0.088, 1e-9);
}

// The library writes to no stream: the locked joints reach the installed
// log handler (the CLI prints it), and nothing is sent without one.
TEST(RobotLoader, LockedJointsGoToTheLogHandlerNotToAStream) {
  std::vector<std::pair<LogLevel, std::string>> got;
  const LogHandler before = set_log_handler(
      [&got](LogLevel level, std::string_view m) { got.emplace_back(level, std::string(m)); });
  testing::internal::CaptureStderr();
  const RobotModel panda = load_robot(test::robot_file("panda"));
  const std::string err = testing::internal::GetCapturedStderr();
  set_log_handler(before);
  EXPECT_EQ(err, "");
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].first, LogLevel::Info);
  EXPECT_EQ(got[0].second,
            panda.name() +
                ": locked 2 joint(s) off the base-to-panda_hand chain at their neutral position: "
                "panda_finger_joint1, panda_finger_joint2");
  // Without a handler the message is dropped, still not printed.
  const LogHandler none = set_log_handler({});
  testing::internal::CaptureStderr();
  (void)load_robot(test::robot_file("panda"));
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  set_log_handler(none);
}

TEST(RobotLoader, PackagePathContinuousJointAndLockedBranch) {
  const std::string pkgs = fixture("packages");
  ASSERT_EQ(setenv("HMPC_PACKAGE_PATH", ("/nonexistent:" + pkgs).c_str(), 1), 0);
  const RobotModel toy = load_robot(fixture("toy.yaml"));
  unsetenv("HMPC_PACKAGE_PATH");
  EXPECT_EQ(toy.description().urdf_path,
            std::filesystem::path(pkgs) / "toy_description/urdf/toy.urdf");
  // continuous `spin` became a revolute joint: nq == nv.
  EXPECT_EQ(toy.nq(), 2);
  EXPECT_EQ(toy.nv(), 2);
  EXPECT_EQ(toy.joint_names(), (std::vector<std::string>{"spin", "bend"}));
  EXPECT_EQ(toy.locked_joints(), (std::vector<std::string>{"finger_joint"}));
  // spin: continuous -> default +-2.75, URDF velocity 1.5; bend: URDF +-1,
  // velocity 0 in the URDF -> default 2.0; acceleration default 0.5.
  EXPECT_DOUBLE_EQ(toy.limits().q_max(0), 2.75);
  EXPECT_DOUBLE_EQ(toy.limits().q_min(1), -1.0);
  EXPECT_DOUBLE_EQ(toy.limits().q_max(1), 1.0);
  EXPECT_DOUBLE_EQ(toy.limits().v_max(0), 1.5);
  EXPECT_DOUBLE_EQ(toy.limits().v_max(1), 2.0);
  EXPECT_DOUBLE_EQ(toy.limits().a_max(0), 0.5);
  // reach: 0.3 (link1 -> link2) + |(0.1, 0, 0.25)| (link2 -> tool).
  EXPECT_NEAR(toy.reach(), 0.3 + std::hypot(0.1, 0.25), 1e-12);
  // FK by hand at q = (a, b): Tz(0.1) Rz(a) Tz(0.3) Rx(0.3) Ry(b) T(0.1, 0, 0.25).
  const double a = 0.4, b = -0.6;
  const Eigen::Isometry3d T =
      Eigen::Translation3d(0, 0, 0.1) * Eigen::AngleAxisd(a, Vector3::UnitZ()) *
      Eigen::Translation3d(0, 0, 0.3) * Eigen::AngleAxisd(0.3, Vector3::UnitX()) *
      Eigen::AngleAxisd(b, Vector3::UnitY()) * Eigen::Translation3d(0.1, 0, 0.25) *
      Eigen::AngleAxisd(0.2, Vector3::UnitY());
  KinematicsData data(toy);
  compute_pose(toy, data, Eigen::Vector2d(a, b));
  EXPECT_LT((data.p - T.translation()).norm(), 1e-12);
  EXPECT_LT((data.R - T.linear()).norm(), 1e-12);
}

// A three-joint URDF chain l0 -j1- l1 -J2- l2 -j3- l3 -fixed- tool, each
// joint 0.3 m above the last; J2's name, its range and an optional mimic
// element are the test's.
std::string three_joint_urdf(const std::string& j2_name, const std::string& j2_limits,
                             const std::string& j3_extra = "") {
  const std::string inertial =
      "<inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" "
      "ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>";
  return "<robot name=\"three\">\n<link name=\"l0\"/>\n"
         "<joint name=\"j1\" type=\"revolute\"><parent link=\"l0\"/><child link=\"l1\"/>"
         "<axis xyz=\"0 0 1\"/><limit lower=\"-2\" upper=\"2\" effort=\"50\" velocity=\"1\"/>"
         "</joint>\n<link name=\"l1\">" +
         inertial +
         "</link>\n"
         "<joint name=\"" +
         j2_name +
         "\" type=\"revolute\"><parent link=\"l1\"/>"
         "<child link=\"l2\"/><origin xyz=\"0 0 0.3\"/><axis xyz=\"0 1 0\"/>" +
         j2_limits + "</joint>\n<link name=\"l2\">" + inertial +
         "</link>\n"
         "<joint name=\"j3\" type=\"revolute\"><parent link=\"l2\"/><child link=\"l3\"/>"
         "<origin xyz=\"0 0 0.3\"/><axis xyz=\"0 1 0\"/>"
         "<limit lower=\"-2\" upper=\"2\" effort=\"50\" velocity=\"1\"/>" +
         j3_extra + "</joint>\n<link name=\"l3\">" + inertial +
         "</link>\n"
         "<joint name=\"tool_joint\" type=\"fixed\"><parent link=\"l3\"/><child link=\"tool\"/>"
         "<origin xyz=\"0 0 0.2\"/></joint>\n<link name=\"tool\"/>\n</robot>\n";
}

RobotDescription urdf_description(const std::string& urdf, const std::string& ee, Vector home) {
  RobotDescription d;
  d.name = "three";
  d.urdf_xml = urdf;
  d.ee_frame = ee;
  d.home = std::move(home);
  return d;
}

const std::string kFreeRange = "<limit lower=\"-2\" upper=\"2\" effort=\"50\" velocity=\"1\"/>";

TEST(RobotLoader, AJointNamedLikeALinkLoadsAndTheSharedNameMeansTheLink) {
  // J2 is called "l2", the name of its own child link (legal URDF).
  const RobotModel clash(
      urdf_description(three_joint_urdf("l2", kFreeRange), "l2", Vector::Zero(2)));
  const RobotModel plain(
      urdf_description(three_joint_urdf("j2", kFreeRange), "l2", Vector::Zero(2)));
  EXPECT_EQ(clash.joint_names(), (std::vector<std::string>{"j1", "l2"}));
  // ee_frame "l2" is the link l2 (0.3 m up the chain), as in the plain arm.
  KinematicsData a(clash), b(plain);
  compute_pose(clash, a, Eigen::Vector2d(0.4, -0.7));
  compute_pose(plain, b, Eigen::Vector2d(0.4, -0.7));
  EXPECT_LT((a.p - b.p).norm(), 1e-12);
  EXPECT_LT((a.R - b.R).norm(), 1e-12);
  EXPECT_NEAR(a.p.norm(), 0.3, 1e-12);
}

TEST(RobotLoader, AChainJointWithLowerEqualUpperIsLockedThere) {
  const double at = 0.6;
  const std::string fixed = "<limit lower=\"0.6\" upper=\"0.6\" effort=\"50\" velocity=\"1\"/>";
  const RobotModel locked(urdf_description(three_joint_urdf("j2", fixed), "tool", Vector::Zero(2)));
  const RobotModel free(
      urdf_description(three_joint_urdf("j2", kFreeRange), "tool", Vector::Zero(3)));
  EXPECT_EQ(locked.nv(), 2);
  EXPECT_EQ(locked.joint_names(), (std::vector<std::string>{"j1", "j3"}));
  EXPECT_EQ(locked.locked_joints(), (std::vector<std::string>{"j2"}));
  EXPECT_EQ(locked.locked_positions(), (std::vector<double>{at}));
  // Never the invented +-2.75 range: the joint does not move at all, and
  // the others keep their URDF limits.
  EXPECT_DOUBLE_EQ(locked.limits().q_max(0), 2.0);
  EXPECT_DOUBLE_EQ(locked.limits().q_min(1), -2.0);
  // The locked arm is the free one with j2 held at 0.6 rad.
  KinematicsData a(locked), b(free);
  for (const auto& [q1, q3] : {std::pair{0.0, 0.0}, std::pair{0.5, -1.1}, std::pair{-1.9, 1.3}}) {
    compute_pose(locked, a, Eigen::Vector2d(q1, q3));
    compute_pose(free, b, Eigen::Vector3d(q1, at, q3));
    EXPECT_LT((a.p - b.p).norm(), 1e-12);
    EXPECT_LT((a.R - b.R).norm(), 1e-12);
  }
}

// A home may list every joint of the URDF chain, the locked one included,
// when that entry is its locked value; it is dropped, and the log says so.
TEST(RobotLoader, AHomeOverTheWholeChainTakesTheLockedJointsValue) {
  const std::string fixed = "<limit lower=\"0.6\" upper=\"0.6\" effort=\"50\" velocity=\"1\"/>";
  std::vector<std::string> said;
  const LogHandler before =
      set_log_handler([&said](LogLevel, std::string_view m) { said.emplace_back(m); });
  const RobotModel full(
      urdf_description(three_joint_urdf("j2", fixed), "tool", Eigen::Vector3d(0.4, 0.6, -0.3)));
  set_log_handler(before);
  EXPECT_EQ(full.home(), Eigen::Vector2d(0.4, -0.3));
  ASSERT_FALSE(said.empty());
  EXPECT_NE(said.back().find("home over the chain's 3 joints; the locked joints' entries (j2)"),
            std::string::npos)
      << said.back();
  // The short home is still the controlled joints' own.
  EXPECT_EQ(RobotModel(
                urdf_description(three_joint_urdf("j2", fixed), "tool", Eigen::Vector2d(0.4, -0.3)))
                .home(),
            full.home());
  auto error_of = [&](const Vector& home) -> std::string {
    try {
      (void)RobotModel(urdf_description(three_joint_urdf("j2", fixed), "tool", home));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  const std::string wrong = error_of(Eigen::Vector3d(0.4, 0.5, -0.3));
  EXPECT_NE(wrong.find("home[1]"), std::string::npos) << wrong;
  EXPECT_NE(wrong.find("'j2', which is locked at 0.6"), std::string::npos) << wrong;
  // A controlled joint's entry outside its limits is named by its index in the file.
  const std::string outside = error_of(Eigen::Vector3d(0.4, 0.6, -2.5));
  EXPECT_NE(outside.find("home[2]"), std::string::npos) << outside;
  EXPECT_NE(outside.find("outside the limits"), std::string::npos) << outside;
  const std::string four = error_of(Eigen::Vector4d(0.4, 0.6, -0.3, 0.0));
  EXPECT_NE(four.find("has 4 values, the robot has 2 joints (j1, j3) (or 3 over every joint"),
            std::string::npos)
      << four;
}

TEST(RobotLoader, LockHoldsAChainJointAtTheFilesValue) {
  RobotDescription d =
      urdf_description(three_joint_urdf("j2", kFreeRange), "tool", Vector::Zero(2));
  d.lock = {{"j2", -0.7}};
  const RobotModel locked(d);
  const RobotModel free(
      urdf_description(three_joint_urdf("j2", kFreeRange), "tool", Vector::Zero(3)));
  EXPECT_EQ(locked.joint_names(), (std::vector<std::string>{"j1", "j3"}));
  EXPECT_EQ(locked.locked_joints(), (std::vector<std::string>{"j2"}));
  EXPECT_EQ(locked.locked_positions(), (std::vector<double>{-0.7}));
  KinematicsData a(locked), b(free);
  compute_pose(locked, a, Eigen::Vector2d(0.3, 1.1));
  compute_pose(free, b, Eigen::Vector3d(0.3, -0.7, 1.1));
  EXPECT_LT((a.p - b.p).norm(), 1e-12);
  EXPECT_LT((a.R - b.R).norm(), 1e-12);
  // Off the chain (ee frame l2: j3 is off it) the file's value wins over
  // the neutral position.
  RobotDescription off =
      urdf_description(three_joint_urdf("j2", kFreeRange), "l2", Vector::Zero(2));
  off.lock = {{"j3", 0.4}};
  const RobotModel m(off);
  EXPECT_EQ(m.locked_joints(), (std::vector<std::string>{"j3"}));
  EXPECT_EQ(m.locked_positions(), (std::vector<double>{0.4}));
}

TEST(RobotLoader, LockRefusesAJointThatIsNotThereOrAValueOutsideItsRange) {
  RobotDescription d =
      urdf_description(three_joint_urdf("j2", kFreeRange), "tool", Vector::Zero(2));
  d.lock = {{"j9", 0.0}};
  try {
    const RobotModel m(d);
    FAIL() << "lock of a missing joint accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "lock.j9");
    EXPECT_NE(e.message().find("joints: j1, j2, j3"), std::string::npos) << e.what();
  }
  d.lock = {{"j2", 2.5}};
  try {
    const RobotModel m(d);
    FAIL() << "lock outside the range accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "lock.j2");
    EXPECT_NE(e.message().find("outside the URDF's range [-2, 2]"), std::string::npos) << e.what();
  }
}

// A joint off the chain that shares its name with a link (the SO-100's
// "gripper") is locked; Pinocchio's reduction alone refuses the name.
TEST(RobotLoader, AnOffChainJointNamedLikeALinkIsLocked) {
  const RobotModel m(
      urdf_description(three_joint_urdf("j2", kFreeRange, ""), "l2", Vector::Zero(2)));
  std::string urdf = three_joint_urdf("j2", kFreeRange);
  const std::string from = "<joint name=\"j3\"";
  urdf.replace(urdf.find(from), from.size(), "<joint name=\"l3\"");
  const RobotModel clash(urdf_description(urdf, "l2", Vector::Zero(2)));
  EXPECT_EQ(clash.locked_joints(), (std::vector<std::string>{"l3"}));
  EXPECT_EQ(clash.joint_names(), m.joint_names());
  KinematicsData a(clash), b(m);
  compute_pose(clash, a, Eigen::Vector2d(0.2, -0.9));
  compute_pose(m, b, Eigen::Vector2d(0.2, -0.9));
  EXPECT_LT((a.p - b.p).norm(), 1e-12);
}

// No home in the file: the rule's choice, inside the middle half of every
// range, the same on every load, above the base plane, and at least as
// dexterous (position rows) as the middle of the ranges.
TEST(RobotLoader, WithoutAHomeTheRuleChoosesOne) {
  RobotDescription d = urdf_description(three_joint_urdf("j2", kFreeRange), "tool", Vector());
  d.home_auto = true;
  const RobotModel a(d), b(d);
  ASSERT_TRUE(a.home_chosen());
  EXPECT_EQ(a.home(), b.home());
  const JointLimits& L = a.limits();
  for (int i = 0; i < a.nv(); ++i) {
    const double quarter = 0.25 * (L.q_max[i] - L.q_min[i]);
    EXPECT_GE(a.home()[i], L.q_min[i] + quarter);
    EXPECT_LE(a.home()[i], L.q_max[i] - quarter);
  }
  KinematicsData kin(a);
  compute_pose_jacobian(a, kin, a.home());
  EXPECT_GE(kin.p.z(), 0.0);
  const double chosen = smallest_singular_value(kin.J, 0, 3);
  compute_pose_jacobian(a, kin, 0.5 * (L.q_min + L.q_max));
  EXPECT_GT(chosen, smallest_singular_value(kin.J, 0, 3));
  const RobotModel given(urdf_description(three_joint_urdf("j2", kFreeRange), "tool", a.home()));
  EXPECT_FALSE(given.home_chosen());
}

TEST(RobotLoader, AMimicJointOnTheChainIsRefusedByName) {
  const std::string urdf =
      three_joint_urdf("j2", kFreeRange, "<mimic joint=\"j1\" multiplier=\"2\" offset=\"0\"/>");
  try {
    const RobotModel m(urdf_description(urdf, "tool", Vector::Zero(3)));
    FAIL() << "a mimic joint on the chain was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "urdf");
    EXPECT_NE(e.message().find("joint 'j3' on the chain mimics 'j1'"), std::string::npos)
        << e.what();
  }
  // Off the chain (the ee frame before j3) it is locked like any other.
  const RobotModel before(urdf_description(urdf, "l2", Vector::Zero(2)));
  EXPECT_EQ(before.locked_joints(), (std::vector<std::string>{"j3"}));
}

TEST(RobotLoader, RelativeUrdfAndLimitOverrides) {
  const RobotModel toy = load_robot(fixture("toy_relative.yaml"));
  EXPECT_TRUE(toy.description().urdf_path.string().find("tests/data/robot/packages") !=
              std::string::npos);
  EXPECT_DOUBLE_EQ(toy.limits().q_max(0), 0.8);
  EXPECT_DOUBLE_EQ(toy.limits().q_min(1), -0.8);  // overrides the URDF's +-1 too
  EXPECT_DOUBLE_EQ(toy.limits().v_max(0), 1.0);
  EXPECT_DOUBLE_EQ(toy.limits().a_max(1), 0.25);
}

// Without overrides every limit the URDF gives is kept: toy.urdf's `bend`
// is [-1, 1] rad, `spin` 1.5 rad/s, both 10 N m (spin is continuous and
// bend's velocity 0: those two get the defaults).
TEST(RobotLoader, UrdfLimitsAreKeptWhereTheUrdfGivesThem) {
  const RobotModel toy = load_robot(fixture("toy_urdf_limits.yaml"));
  EXPECT_DOUBLE_EQ(toy.limits().q_min(1), -1.0);
  EXPECT_DOUBLE_EQ(toy.limits().q_max(1), 1.0);
  EXPECT_DOUBLE_EQ(toy.limits().v_max(0), 1.5);
  const auto plant = make_plant(PlantKind::Mujoco, toy, 0.01);
  EXPECT_DOUBLE_EQ(plant->effort_limit()(0), 10.0);
  EXPECT_DOUBLE_EQ(plant->effort_limit()(1), 10.0);
}

// `limits:` lists, one entry per joint, replace the URDF's values joint by
// joint: asymmetric and one-sided position ranges, velocity, acceleration
// and effort (the effort reaches the physics plant).
TEST(RobotLoader, PerJointLimitOverrides) {
  const RobotModel toy = load_robot(fixture("toy_per_joint.yaml"));
  const RobotDescription& d = toy.description();
  ASSERT_EQ(d.limit_position_each.size(), 2u);
  EXPECT_DOUBLE_EQ(toy.limits().q_min(0), -0.5);
  EXPECT_DOUBLE_EQ(toy.limits().q_max(0), 2.0);  // the continuous joint too
  EXPECT_DOUBLE_EQ(toy.limits().q_min(1), 0.0);
  EXPECT_DOUBLE_EQ(toy.limits().q_max(1), 0.9);
  EXPECT_DOUBLE_EQ(toy.limits().v_max(0), 0.7);
  EXPECT_DOUBLE_EQ(toy.limits().v_max(1), 1.1);
  EXPECT_DOUBLE_EQ(toy.limits().a_max(0), 0.3);
  EXPECT_DOUBLE_EQ(toy.limits().a_max(1), 0.6);
  const auto plant = make_plant(PlantKind::Mujoco, toy, 0.01);
  EXPECT_DOUBLE_EQ(plant->effort_limit()(0), 4.0);
  EXPECT_DOUBLE_EQ(plant->effort_limit()(1), 6.0);
}

TEST(RobotLoader, ShortAndLongModuleFormsAgree) {
  const RobotDescription s = load_robot_description(fixture("forms_short.yaml"));
  const RobotDescription l = load_robot_description(fixture("forms_long.yaml"));
  ASSERT_EQ(s.modules.size(), 6u);
  ASSERT_EQ(l.modules.size(), 6u);
  for (std::size_t i = 0; i < s.modules.size(); ++i) {
    EXPECT_EQ(s.modules[i].type, l.modules[i].type) << i;
    EXPECT_DOUBLE_EQ(s.modules[i].length, l.modules[i].length) << i;
    EXPECT_DOUBLE_EQ(s.modules[i].angle_deg, l.modules[i].angle_deg) << i;
    EXPECT_DOUBLE_EQ(s.modules[i].twist_deg, l.modules[i].twist_deg) << i;
  }
  EXPECT_EQ(s.modules[3].type, ModuleType::Bend);
  EXPECT_DOUBLE_EQ(s.modules[3].angle_deg, 30.0);
  EXPECT_DOUBLE_EQ(s.modules[5].length, 0.1);
  EXPECT_EQ(s.urdf_xml, l.urdf_xml);
  // Defaults: bend 45 deg, end_effector 0.189 m; the twist of C's wrist elbow.
  const RobotDescription c = load_robot_description(test::robot_file("C"));
  EXPECT_DOUBLE_EQ(c.modules[2].angle_deg, 45.0);
  EXPECT_DOUBLE_EQ(c.modules[6].twist_deg, 90.0);
  EXPECT_DOUBLE_EQ(c.modules.back().length, 0.189);
  EXPECT_EQ(c.name, "morphology_C");
}

struct BadInput {
  std::string file;
  std::string field;    // InputError::field()
  int line;             // expected line, -1: not checked
  std::string message;  // substring of what()
};

void PrintTo(const BadInput& b, std::ostream* os) { *os << b.file; }

class RobotBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(RobotBadInput, ThrowsInputErrorNamingFileFieldAndLine) {
  const BadInput& b = GetParam();
  const std::string path = fixture(b.file);
  try {
    const RobotModel model = load_robot(path);
    FAIL() << b.file << " loaded";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.field(), b.field) << e.what();
    if (b.line > 0) {
      EXPECT_EQ(e.line(), b.line) << e.what();
    }
    EXPECT_NE(std::string(e.what()).find(b.message), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(b.file), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, RobotBadInput,
    ::testing::Values(
        BadInput{"does_not_exist.yaml", "", -1, "cannot read"},
        BadInput{"malformed.yaml", "", 3, "malformed YAML"},
        BadInput{"unknown_module.yaml", "modules[1]", 4, "did you mean 'elbow'"},
        BadInput{"unknown_key.yaml", "limts", 4, "did you mean 'limits'"},
        BadInput{"unknown_module_key.yaml", "modules[1].lenght", 4, "did you mean 'length'"},
        BadInput{"link_no_length.yaml", "modules[1]", 2, "needs a length"},
        BadInput{"both_forms.yaml", "modules", -1, "not both"},
        BadInput{"home_length.yaml", "home", 3, "has 2 values"},
        BadInput{"home_length_urdf.yaml", "home", 4, "has 3 values"},
        BadInput{"home_outside.yaml", "home[1]", 3, "outside the limits"},
        BadInput{"urdf_missing.yaml", "urdf", 2, "not found"},
        BadInput{"urdf_malformed.yaml", "urdf", 2, "malformed URDF"},
        BadInput{"urdf_no_ee.yaml", "ee_frame", 3, "no frame 'tool9'"},
        BadInput{"limits_nan.yaml", "limits.velocity", 4, "finite"},
        BadInput{"limits_inf.yaml", "limits.position", 4, "finite"},
        BadInput{"limits_inverted.yaml", "limits.acceleration", 7, "> 0"},
        BadInput{"limits_zero.yaml", "limits.position", 4, "> 0"},
        BadInput{"duplicate_key.yaml", "home", 4, "duplicate key"},
        BadInput{"limits_count.yaml", "limits.velocity", 6,
                 "has 3 entries, the robot has 2 joints (spin, bend)"},
        BadInput{"limits_pair_empty.yaml", "limits.position[1]", 8,
                 "lower 0.5 must be below upper 0.5"},
        BadInput{"limits_pair_short.yaml", "limits.position[1]", 6, "expected [lower, upper]"},
        BadInput{"limits_each_negative.yaml", "limits.effort[1]", 5, "must be > 0, got -2"},
        BadInput{"limits_each_empty.yaml", "limits.acceleration", 5, "one value per joint"},
        BadInput{"limits_home_outside_each.yaml", "home[1]", 4, "outside the limits [0.4, 0.9]"}));

TEST(RobotLoader, DescribeModularRobotChecksHome) {
  Module yaw;
  yaw.type = ModuleType::Yaw;
  EXPECT_THROW(describe_modular_robot("x", {yaw}, Vector::Zero(2)), InputError);
  EXPECT_THROW(describe_modular_robot("x", {}, Vector::Zero(0)), InputError);
  const RobotModel m(describe_modular_robot("x", {yaw}, Vector::Constant(1, 0.3)));
  EXPECT_EQ(m.nv(), 1);
  // A name with XML metacharacters still gives a well-formed URDF.
  const RobotModel odd(describe_modular_robot("a<b>&\"c\"", {yaw}, Vector::Zero(1)));
  EXPECT_EQ(odd.nv(), 1);
  EXPECT_DOUBLE_EQ(m.home()(0), 0.3);
}

}  // namespace
}  // namespace hmpc
