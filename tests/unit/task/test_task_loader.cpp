// Task files: the shipped tasks load and mean what they say; every bad input
// gives an InputError naming the file, the field and (where it has one) the line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "hmpc/io/task_file.hpp"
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
        BadCase{"zero_duration.yaml", "spiral.duration", 1, "must be in [0.001, 1e+06] s"},
        BadCase{"negative_radius.yaml", "spiral.radius", 1, "must be in (0, 10] m"},
        BadCase{"zero_turns.yaml", "spiral.turns", 1, "must be in (0, 1000]"},
        BadCase{"zero_velocity.yaml", "max_velocity", 1, "must be in [0.0001, 10] m/s"},
        BadCase{"negative_angular_velocity.yaml", "max_angular_velocity", 3,
                "must be in [0.0001, 100] rad/s"},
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
        BadCase{"phases.yaml", "phases[0]", 2, "no motion and no hold"},
        BadCase{"phase_duplicate_name.yaml", "phases[1].name", 6, "already the name of phases[0]"},
        BadCase{"phase_bad_gripper.yaml", "phases[0].gripper", 5, "'open' or 'close'"},
        BadCase{"phase_negative_hold.yaml", "phases[0].hold", 5, "must be in [0, 1e+06] s"},
        BadCase{"phase_missing_velocity.yaml", "phases[0].max_velocity", 4,
                "in the phase or at the top level"},
        BadCase{"phase_target_and_waypoints.yaml", "phases[0].target", 6, "not both"},
        BadCase{"phase_target_is_start.yaml", "phases[0].target", 5, "phase's start"},
        BadCase{"phase_bad_priorities.yaml", "phases[0].priorities.high", 5, "'zz'"},
        BadCase{"phase_unknown_key.yaml", "phases[0].speed", 5, "unknown key"},
        BadCase{"phase_empty_list.yaml", "phases", 4, "empty"},
        BadCase{"phase_with_waypoints.yaml", "phases", 6, "not both"},
        BadCase{"phase_world_frame.yaml", "frame", 2, "frame: start"},
        BadCase{"phase_zero_velocity.yaml", "phases[0].max_velocity", 5,
                "must be in [0.0001, 10] m/s"},
        BadCase{"phase_duplicate_waypoints.yaml", "phases[0].waypoints[1]", 8,
                "same position and orientation"},
        BadCase{"phase_overflow_hold.yaml", "phases[0].hold", 5, "must be in [0, 1e+06] s"},
        BadCase{"duplicate_key.yaml", "max_velocity", 3, "duplicate key"},
        BadCase{"overflow_spiral.yaml", "spiral.radius", 1, "must be in (0, 10] m"},
        BadCase{"overflow_waypoints.yaml", "max_velocity", 1, "must be in [0.0001, 10] m/s"}),
    [](const ::testing::TestParamInfo<BadCase>& p) {
      std::string n = p.param.file;
      return n.substr(0, n.find('.'));
    });

TEST(TaskLoader, ShippedPickPlaceTasksChainTheirPhases) {
  for (const char* f : {"tasks/pick_place_top.yaml", "tasks/pick_place_side.yaml"}) {
    SCOPED_TRACE(f);
    const TaskSpec s = load_task(kRoot / f);
    EXPECT_EQ(s.frame, TaskFrame::Start);
    ASSERT_EQ(s.phases.size(), 6u);
    const char* names[6] = {"approach", "grasp", "lift", "transport", "place", "retreat"};
    int closes = 0, opens = 0;
    for (std::size_t i = 0; i < 6; ++i) {
      const TaskPhase& ph = s.phases[i];
      EXPECT_EQ(ph.name, names[i]);
      EXPECT_EQ(ph.t_begin, i == 0 ? 0.0 : s.phases[i - 1].t_end);
      EXPECT_GT(ph.t_end, ph.t_begin);
      EXPECT_GE(ph.t_motion_end, ph.t_begin);
      EXPECT_LE(ph.t_motion_end, ph.t_end);
      // A 5-DoF arm: never more than 5 high directions.
      EXPECT_LE(std::count(ph.priorities.high.begin(), ph.priorities.high.end(), true), 5);
      closes += ph.gripper_event == "close";
      opens += ph.gripper_event == "open";
    }
    EXPECT_EQ(s.phases[1].gripper_event, "close");
    EXPECT_EQ(s.phases[4].gripper_event, "open");
    EXPECT_EQ(closes, 1);
    EXPECT_EQ(opens, 1);
    EXPECT_NEAR(s.phases[1].t_end - s.phases[1].t_motion_end, 0.5, 1e-12);  // hold
    EXPECT_DOUBLE_EQ(s.phases.back().t_end, s.duration());
    // Starts at the start pose, at rest.
    EXPECT_LT(at(s, 0).p.norm(), 1e-15);
    EXPECT_LT((at(s, 0).R - Matrix3::Identity()).norm(), 1e-15);
  }
}

TEST(TaskLoader, PhaseDefaultsAndOverrides) {
  const TaskSpec s = parse_task(
      "max_velocity: 0.1\nmax_acceleration: 0.2\npriorities: {high: [x, y, z, rx]}\n"
      "phases:\n"
      "  - {name: a, target: {position: [0.1, 0, 0], rpy: [0, 0, 0.5]}, gripper: close}\n"
      "  - {name: b, hold: 2}\n"
      "  - name: c\n"
      "    max_velocity: 0.05\n"
      "    priorities: {high: [z], low: []}\n"
      "    waypoints: [{position: [0.1, 0.1, 0]}, {position: [0, 0.1, 0], rpy: [0, 0, 0]}]\n",
      "inline.yaml");
  ASSERT_EQ(s.phases.size(), 3u);
  const DirectionMask xyzrx{true, true, true, true, false, false};
  EXPECT_EQ(s.phases[0].priorities.high, xyzrx);  // the top-level default
  EXPECT_EQ(s.phases[1].priorities.high, xyzrx);
  EXPECT_EQ(s.phases[2].priorities.high, (DirectionMask{false, false, true, false, false, false}));
  EXPECT_EQ(s.phases[2].priorities.low, (DirectionMask{}));
  EXPECT_EQ(s.phases[0].gripper_event, "close");
  // Phase a: 0.1 m at 0.1 m/s, 0.2 m/s^2 (the quintic_time rule), 0.5 rad at 1, 2 rad/s(^2).
  const double Ta = std::max({0.1 * 15 / 8 / 0.1, std::sqrt(0.1 * 10 / std::sqrt(3.0) / 0.2),
                              0.5 * 15 / 8 / 1.0, std::sqrt(0.5 * 10 / std::sqrt(3.0) / 2.0)});
  EXPECT_NEAR(s.phases[0].t_end, Ta, 1e-12);
  EXPECT_NEAR(s.phases[1].t_end - s.phases[1].t_begin, 2.0, 1e-12);  // hold only
  EXPECT_EQ(s.phases[1].t_motion_end, s.phases[1].t_begin);
  // b holds a's end; c starts there, orientation held until its last waypoint.
  const TaskSample b = at(s, s.phases[1].t_begin + 1.0);
  EXPECT_LT((b.p - Vector3(0.1, 0, 0)).norm(), 1e-12);
  EXPECT_LT((b.R - rpy_to_matrix(Vector3(0, 0, 0.5))).norm(), 1e-12);
  EXPECT_EQ(b.v.norm(), 0.0);
  EXPECT_EQ(b.phase, 1);
  const auto tr = std::dynamic_pointer_cast<const PhasedTrajectory>(s.path);
  ASSERT_TRUE(tr);
  EXPECT_LT((tr->phase_start(2).p - Vector3(0.1, 0, 0)).norm(), 1e-15);
  const TaskSample end = at(s, s.duration());
  EXPECT_LT((end.p - Vector3(0, 0.1, 0)).norm(), 1e-12);
  EXPECT_LT((end.R - Matrix3::Identity()).norm(), 1e-12);
  EXPECT_EQ(end.phase, 2);
  // Phase c is timed by its own 0.05 m/s: two 0.1 m segments.
  const double Tc = std::max(0.1 * 15 / 8 / 0.05, std::sqrt(0.1 * 10 / std::sqrt(3.0) / 0.2));
  EXPECT_GE(s.phases[2].t_end - s.phases[2].t_begin, 2 * Tc - 1e-12);
}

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
