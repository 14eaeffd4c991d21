// The benchmark's reach-out task (hmpc/eval/reach_out.hpp) against a planar
// two-link arm whose singular values are known in closed form, its limit
// stop, and its task file read back by the loader.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "hmpc/eval/reach_out.hpp"
#include "hmpc/io/results.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "support/shipped_robot.hpp"

using namespace hmpc;

namespace {

constexpr double kL = 0.5;  // m, each link

/// A yaw joint and two pitch joints at the world origin, two links of kL
/// along x: in the x-z plane a two-link arm whose shoulder is the first
/// joint's origin. Home: elbow at 90 degrees, the end effector level with
/// the shoulder (q1 = -q2 / 2), so the line out of the first joint is +x.
RobotModel yaw_two_link(double elbow_lower) {
  RobotDescription d;
  d.name = "yaw_two_link";
  d.urdf_xml = R"(<?xml version="1.0"?>
<robot name="yaw_two_link">
  <link name="base"/>
  <link name="turret"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="upper"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="fore"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool"/>
  <joint name="yaw" type="revolute">
    <parent link="base"/><child link="turret"/><axis xyz="0 0 1"/>
    <limit effort="10" lower="-3" upper="3" velocity="1"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/><child link="upper"/><axis xyz="0 1 0"/>
    <limit effort="10" lower="-3" upper="3" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/><origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>
    <limit effort="10" lower="-3" upper="3" velocity="1"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="fore"/><child link="tool"/><origin xyz="0.5 0 0"/>
  </joint>
</robot>)";
  d.ee_frame = "tool";
  d.home = Vector(3);
  d.home << 0.0, -M_PI / 4, M_PI / 2;
  d.limit_position_each = {{-3, 3}, {-3, 3}, {elbow_lower, 3}};
  return RobotModel(d);
}

/// sigma_min of the position rows at distance r from the shoulder along a
/// level line: the planar pair's smaller singular value (the yaw's is r,
/// larger): sigma^2 = ((r^2 + L^2) - sqrt((r^2 + L^2)^2 - 4 det^2)) / 2 with
/// det = L^2 sin(theta2), r = 2 L cos(theta2 / 2).
double sigma_at(double r) {
  const double th = 2 * std::acos(r / (2 * kL));
  const double f = r * r + kL * kL, det = kL * kL * std::sin(th);
  return std::sqrt((f - std::sqrt(f * f - 4 * det * det)) / 2);
}

}  // namespace

TEST(ReachOut, StopsWhereTheClosedFormSigmaFallsToTheFraction) {
  const RobotModel m = yaw_two_link(-3);
  ReachOutOptions o;
  o.max_distance = 0.5;
  const double r0 = std::sqrt(2.0) * kL;
  const std::vector<Vector3> lines = reach_out_directions(m);
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_NEAR((lines[0] - Vector3::UnitX()).norm(), 0.0, 1e-12);
  // Straightening the elbow (+x) reaches the fraction at about 0.28 m;
  // folding it (-x) or the other axes take longer: the +x line is chosen.
  const ReachOut r = make_reach_out(m, o);
  EXPECT_EQ(r.candidate, 0);
  EXPECT_NEAR(r.sigma_home, sigma_at(r0), 1e-9);
  EXPECT_NEAR(r.direction.x(), 1.0, 1e-9);
  EXPECT_NEAR(r.direction.norm(), 1.0, 1e-12);
  EXPECT_EQ(r.stopped_by, ReachOutStop::Sigma);
  // The first walk step at which sigma <= sigma_fraction x sigma_home.
  int k = 1;
  while (sigma_at(r0 + k * o.step) > o.sigma_fraction * r.sigma_home) ++k;
  EXPECT_NEAR(r.distance, k * o.step, 1e-9);
  EXPECT_NEAR(r.sigma_end, sigma_at(r0 + r.distance), 1e-6);
  EXPECT_LE(r.sigma_end, o.sigma_fraction * r.sigma_home);
  // The far point is on the line.
  KinematicsData kin(m);
  compute_pose(m, kin, r.q_end);
  EXPECT_NEAR((kin.p - Vector3(r0 + r.distance, 0, 0)).norm(), 0.0, 1e-6);
  // The task: out and back, rest to rest, timed as a waypoint task.
  TaskSample s;
  r.task.path->sample(0.5 * r.task.duration(), s);
  EXPECT_NEAR((s.p - r.distance * r.direction).norm(), 0.0, 1e-12);
  r.task.path->sample(r.task.duration(), s);
  EXPECT_NEAR(s.p.norm(), 0.0, 1e-12);
}

TEST(ReachOut, AJointLimitStopsTheLineFirst) {
  // The elbow may not straighten below 1.0 rad (+ the 0.05 rad margin):
  // the level line ends where theta2 = 1.05.
  const RobotModel m = yaw_two_link(1.0);
  ReachOutOptions o;
  const ReachOut r = reach_out_along(m, Vector3::UnitX(), o);
  EXPECT_EQ(r.stopped_by, ReachOutStop::Limit);
  const double far = 2 * kL * std::cos(0.5 * (1.0 + o.limit_margin)) - std::sqrt(2.0) * kL;
  EXPECT_LE(r.distance, far + 1e-9);
  EXPECT_GT(r.distance, far - o.step - 1e-9);
  EXPECT_GE(r.q_end[2], 1.0 + o.limit_margin - 1e-12);
}

TEST(ReachOut, ItsTaskFileLoadsBackAsTheSameTask) {
  const RobotModel& d = hmpc::testing::shipped_robot("D");
  const ReachOutOptions o;
  const ReachOut r = make_reach_out(d, o);
  EXPECT_GT(r.distance, 0.01);
  const std::string yaml = reach_out_task_yaml(r, d, o);
  const TaskSpec t = parse_task(yaml, "reach_out_D.yaml");
  EXPECT_EQ(t.name, "reach_out");
  EXPECT_NEAR(t.duration(), r.task.duration(), 1e-12);
  TaskSample a, b;
  for (double f : {0.1, 0.3, 0.5, 0.8}) {
    t.path->sample(f * t.duration(), a);
    r.task.path->sample(f * t.duration(), b);
    EXPECT_NEAR((a.p - b.p).norm(), 0.0, 1e-12);
  }
  for (int j = 0; j < d.nv(); ++j) {
    EXPECT_GE(r.q_end[j], d.limits().q_min[j]);
    EXPECT_LE(r.q_end[j], d.limits().q_max[j]);
  }
}

TEST(ReachOut, RefusesBadOptions) {
  const RobotModel m = yaw_two_link(-3);
  for (double f : {0.0, 1.0, -0.1, std::nan("")}) {
    ReachOutOptions o;
    o.sigma_fraction = f;
    EXPECT_THROW(make_reach_out(m, o), std::invalid_argument) << f;
  }
  ReachOutOptions o;
  o.step = 0;
  EXPECT_THROW(make_reach_out(m, o), std::invalid_argument);
  o = {};
  o.max_distance = o.step / 2;
  EXPECT_THROW(make_reach_out(m, o), std::invalid_argument);
  EXPECT_THROW(reach_out_along(m, Vector3(1, 1, 0), {}), std::invalid_argument);
}

TEST(ReachOut, TheChosenLineIsTheShortestToTheFraction) {
  const RobotModel& d = hmpc::testing::shipped_robot("D");
  const ReachOut r = make_reach_out(d);
  const std::vector<Vector3> lines = reach_out_directions(d);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const ReachOut c = reach_out_along(d, lines[i]);
    if (c.stopped_by == ReachOutStop::Sigma && r.stopped_by == ReachOutStop::Sigma) {
      EXPECT_GE(c.distance, r.distance) << i;
    }
  }
  EXPECT_EQ(r.stopped_by, ReachOutStop::Sigma);
}
