// Task files: the shipped tasks load and mean what they say; every bad input
// gives an InputError naming the file, the field and (where it has one) the line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "hmpc/task/trajectory.hpp"

namespace hmpc {
namespace {

const std::filesystem::path kRoot = HMPC_SOURCE_DIR;
const std::filesystem::path kData = kRoot / "tests/data/task";

TaskSample at(const TaskSpec& s, double t) {
  TaskSample out;
  s.path->sample(t, out);
  return out;
}

// Hand-written Rz(y) Ry(p) Rx(r), element by element.
Matrix3 rpy_ref(double r, double p, double y) {
  const double cr = std::cos(r), sr = std::sin(r), cp = std::cos(p), sp = std::sin(p),
               cy = std::cos(y), sy = std::sin(y);
  Matrix3 R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

TEST(TaskLoader, RpyConvention) {
  EXPECT_LT((rpy_to_matrix(Vector3(0.3, -0.7, 1.9)) - rpy_ref(0.3, -0.7, 1.9)).norm(), 1e-15);
  // roll about x only
  EXPECT_NEAR(rpy_to_matrix(Vector3(0.5, 0, 0))(2, 1), std::sin(0.5), 1e-15);
}

TEST(TaskLoader, ShippedSpiral) {
  const TaskSpec s = load_task(kRoot / "tasks/spiral.yaml");
  EXPECT_EQ(s.name, "spiral");
  EXPECT_EQ(s.frame, TaskFrame::Start);
  EXPECT_DOUBLE_EQ(s.duration(), 30.0);
  ASSERT_EQ(s.phases.size(), 1u);
  EXPECT_EQ(s.phases[0].name, "main");
  EXPECT_EQ(s.phases[0].t_begin, 0.0);
  EXPECT_EQ(s.phases[0].t_end, 30.0);
  EXPECT_EQ(s.phases[0].gripper_event, "");
  const DirectionMask high{true, true, true, false, false, false};
  const DirectionMask low{false, false, false, true, true, true};
  EXPECT_EQ(s.phases[0].priorities.high, high);
  EXPECT_EQ(s.phases[0].priorities.low, low);
  EXPECT_LT(at(s, 0).p.norm(), 1e-15);
  EXPECT_LT((at(s, 30).p - Vector3(0, 0, 0.08)).norm(), 1e-12);
  // t = 15 is s = 1/2 (the quintic is symmetric): exactly one turn, back
  // above the start, risen one pitch.
  EXPECT_LT((at(s, 15).p - Vector3(0, 0, 0.04)).norm(), 1e-12);
  // Radius: the point half a turn in is 2 r from the start in x.
  double max_dx = 0;
  for (int j = 0; j <= 3000; ++j) max_dx = std::max(max_dx, -at(s, 30.0 * j / 3000).p.x());
  EXPECT_NEAR(max_dx, 0.16, 1e-6);
}

TEST(TaskLoader, ShippedSquare) {
  const TaskSpec s = load_task(kRoot / "tasks/square.yaml");
  EXPECT_EQ(s.name, "square");
  const auto tr = std::dynamic_pointer_cast<const WaypointTrajectory>(s.path);
  ASSERT_TRUE(tr);
  EXPECT_DOUBLE_EQ(tr->limits().max_velocity, 0.05);
  EXPECT_DOUBLE_EQ(tr->limits().max_acceleration, 0.1);
  EXPECT_DOUBLE_EQ(tr->limits().max_angular_velocity, 0.5);  // 0.05 / 0.1 m
  EXPECT_DOUBLE_EQ(tr->limits().max_angular_acceleration, 1.0);
  const auto& T = tr->waypoint_times();
  ASSERT_EQ(T.size(), 5u);
  const Vector3 P[5] = {{0, 0, 0}, {0.1, 0, 0}, {0.1, 0.1, 0}, {0, 0.1, 0}, {0, 0, 0}};
  const Matrix3 R[5] = {Matrix3::Identity(), rpy_ref(0, 0, 0.3), rpy_ref(0.2, 0, 0.3),
                        rpy_ref(0.2, -0.2, 0), Matrix3::Identity()};
  for (int i = 0; i < 5; ++i) {
    EXPECT_LT((at(s, T[i]).p - P[i]).norm(), 1e-12) << i;
    EXPECT_LT((at(s, T[i]).R - R[i]).norm(), 1e-12) << i;
  }
  // Sides of 0.1 m: velocity-bound (15/8 * 0.1 / 0.05 = 3.75 s) vs
  // acceleration-bound (sqrt(10/sqrt(3) * 0.1 / 0.1) = 2.40 s): 3.75 s each.
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(T[i + 1] - T[i], 3.75, 1e-12);
}

TEST(TaskLoader, RotationOnlyHeldRpyWorldFrameExplicitAngularLimits) {
  const TaskSpec s = load_task(kData / "valid_rotate_only.yaml");
  EXPECT_EQ(s.name, "turn");
  EXPECT_EQ(s.frame, TaskFrame::World);
  const auto tr = std::dynamic_pointer_cast<const WaypointTrajectory>(s.path);
  ASSERT_TRUE(tr);
  const auto& T = tr->waypoint_times();
  ASSERT_EQ(T.size(), 3u);
  // Segment 0 rotates 1 rad about z: velocity-bound 15/8 / 0.4, accel-bound
  // sqrt(10/sqrt(3) / 0.8).
  EXPECT_NEAR(T[1], std::max(15.0 / 8.0 / 0.4, std::sqrt(10.0 / std::sqrt(3.0) / 0.8)), 1e-12);
  EXPECT_LT((at(s, T[2]).R - rpy_ref(0, 0, 1.0)).norm(), 1e-12);  // held from waypoint 1
  EXPECT_LT((at(s, T[2]).p - Vector3(0.3, 0.1, 0.5)).norm(), 1e-12);
  EXPECT_LT((at(s, 0.0).R - Matrix3::Identity()).norm(), 1e-15);  // first without rpy: identity
  // World frame: the reference ignores the start pose.
  const TaskReference ref(s, Vector3(1, 1, 1), rpy_ref(1, 0, 0));
  TaskSample o;
  ref.sample(T[1], o);
  EXPECT_LT((o.p - Vector3(0.3, 0, 0.5)).norm(), 1e-12);
  EXPECT_EQ(s.phases[0].priorities.high, (DirectionMask{true, true, true, false, false, false}));
}

TEST(TaskLoader, LowDefaultsToTheOtherDirections) {
  const TaskSpec s = load_task(kData / "valid_priorities.yaml");
  EXPECT_EQ(s.name, "valid_priorities");  // default: the file's stem
  EXPECT_EQ(s.phases[0].priorities.high, (DirectionMask{true, true, true, false, false, true}));
  EXPECT_EQ(s.phases[0].priorities.low, (DirectionMask{false, false, false, true, true, false}));
  const Vector3 ax = Vector3(1, 1, 0).normalized();
  EXPECT_NEAR(at(s, 10).p.dot(ax), -0.02 * 0.5, 1e-12);
}

struct BadCase {
  const char* file;
  const char* field;
  int line;              // expected line, or 0 to skip the check
  const char* contains;  // expected in what(), or ""
};

class BadTask : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadTask, NamesFileFieldAndLine) {
  const BadCase c = GetParam();
  const auto path = kData / c.file;
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  try {
    load_task(path);
    FAIL() << c.file << " was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), c.field) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), path.string());
    if (c.line > 0) {
      EXPECT_EQ(e.line(), c.line) << e.what();
    }
    EXPECT_NE(std::string(e.what()).find(c.contains), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, BadTask,
    ::testing::Values(
        BadCase{"malformed.yaml", "yaml", 0, "malformed YAML"},
        BadCase{"empty.yaml", "yaml", 0, "empty"}, BadCase{"not_a_map.yaml", "yaml", 1, "mapping"},
        BadCase{"unknown_key.yaml", "max_velocty", 2, "did you mean 'max_velocity'"},
        BadCase{"unknown_spiral_key.yaml", "spiral.raduis", 1, "did you mean 'radius'"},
        BadCase{"unknown_waypoint_key.yaml", "waypoints[1].positon", 5, "did you mean 'position'"},
        BadCase{"missing_max_velocity.yaml", "max_velocity", 0, "missing"},
        BadCase{"missing_spiral_radius.yaml", "spiral.radius", 1, "missing"},
        BadCase{"missing_position.yaml", "waypoints[1].position", 5, "missing"},
        BadCase{"neither_form.yaml", "waypoints", 0, "spiral"},
        BadCase{"wrong_type_position.yaml", "waypoints[0].position", 4, "list of 3"},
        BadCase{"wrong_type_number.yaml", "max_velocity", 1, "'fast'"},
        BadCase{"wrong_length_rpy.yaml", "waypoints[1].rpy", 5, "list of 3"},
        BadCase{"wrong_type_waypoints.yaml", "waypoints", 3, "list"},
        BadCase{"wrong_type_name.yaml", "name", 1, "string"},
        BadCase{"nonfinite_position.yaml", "waypoints[1].position[1]", 5, "finite"},
        BadCase{"nonfinite_limit.yaml", "max_acceleration", 2, "finite"},
        BadCase{"zero_duration.yaml", "spiral.duration", 1, "> 0"},
        BadCase{"negative_radius.yaml", "spiral.radius", 1, "> 0"},
        BadCase{"zero_turns.yaml", "spiral.turns", 1, "> 0"},
        BadCase{"zero_velocity.yaml", "max_velocity", 1, "> 0"},
        BadCase{"negative_angular_velocity.yaml", "max_angular_velocity", 3, "> 0"},
        BadCase{"empty_waypoints.yaml", "waypoints", 3, "empty"},
        BadCase{"one_waypoint.yaml", "waypoints", 0, "at least 2"},
        BadCase{"duplicate_waypoints.yaml", "waypoints[2]", 6, "same position and orientation"},
        BadCase{"zero_axis.yaml", "spiral.axis", 1, "zero"},
        BadCase{"both_forms.yaml", "spiral", 6, "not both"},
        BadCase{"bad_frame.yaml", "frame", 1, "did you mean 'start'"},
        BadCase{"direction_in_both.yaml", "priorities.low", 1, "'rz' is in both"},
        BadCase{"empty_high.yaml", "priorities.high", 1, "at least one"},
        BadCase{"unknown_direction.yaml", "priorities.high", 1, "'zz'"},
        BadCase{"repeated_direction.yaml", "priorities.high", 1, "listed twice"},
        BadCase{"missing_high.yaml", "priorities.high", 1, "missing"},
        BadCase{"spiral_with_limits.yaml", "max_velocity", 1, "only for 'waypoints'"},
        BadCase{"phases.yaml", "phases", 1, "not supported"},
        BadCase{"duplicate_key.yaml", "max_velocity", 3, "duplicate key"},
        BadCase{"overflow_spiral.yaml", "spiral", 1, "overflow"},
        BadCase{"overflow_waypoints.yaml", "waypoints[1]", 0, "not finite"}),
    [](const ::testing::TestParamInfo<BadCase>& p) {
      std::string n = p.param.file;
      return n.substr(0, n.find('.'));
    });

TEST(TaskLoader, UnreadableFiles) {
  try {
    load_task(kData / "does_not_exist.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "file");
    EXPECT_NE(std::string(e.what()).find("does_not_exist.yaml"), std::string::npos);
  }
  try {
    load_task(kData);  // a directory
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "file");
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos);
  }
}

TEST(TaskLoader, ParseTaskNamesTheSource) {
  try {
    parse_task("spiral: {radius: 0.1, pitch: 0, turns: 1, duration: -2}\n", "inline.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "spiral.duration");
    EXPECT_EQ(e.line(), 1);
    EXPECT_EQ(std::string(e.what()).rfind("inline.yaml:1: spiral.duration:", 0), 0u) << e.what();
  }
  const TaskSpec s = parse_task(
      "max_velocity: 0.1\nmax_acceleration: 0.2\nwaypoints: [{position: [0,0,0]}, "
      "{position: [0,0,0.1]}]\n",
      "inline.yaml");
  EXPECT_EQ(s.name, "inline");
  EXPECT_EQ(s.source, "inline.yaml");
  EXPECT_GT(s.duration(), 0.0);
}

}  // namespace
}  // namespace hmpc
