// Joint limits hold on the true state of the plant, whatever the controller
// measures: every controller, on A-E, UR5 and Panda, under a one-period
// command delay, measurement noise (1e-4 rad, 1e-3 rad/s) and both (with
// the default velocity_source, command, and both also with measured), on the
// shipped spiral and on a task that drives the base joint into its position limit,
// on the kinematic plant and on the MuJoCo plant. The controller is told the
// delay and the noise (RunOptions::inform_controller), as a datasheet would.
// Also: no applied torque above its joint's effort limit.
//
// A large matrix: CTest runs it as two shards (tests/CMakeLists.txt).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "hmpc/eval/run.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "support/shipped_robot.hpp"

using namespace hmpc;

namespace {

const std::vector<std::string> kRobots = {"A", "B", "C", "D", "E", "ur5", "panda"};

struct Disturbance {
  const char* name;
  bool delay;
  double noise_q, noise_v;
  VelocitySource source = VelocitySource::Command;  ///< the controller's (the default)
};
/// The last one with the measured velocity (hqp's shipped tuned file).
const std::vector<Disturbance> kDisturbances = {
    {"delay", true, 0.0, 0.0},
    {"noise", false, 1e-4, 1e-3},
    {"delay_noise", true, 1e-4, 1e-3},
    {"delay_noise_measured", true, 1e-4, 1e-3, VelocitySource::Measured}};

const RobotModel& robot(const std::string& name) { return hmpc::testing::shipped_robot(name); }

/// The ee path of one joint turning alone from home to 0.3 rad past its
/// nearest finite position limit (of the joints whose turn moves the ee by
/// at least 5 cm), the others held at home: the least joint motion that
/// tracks it turns that joint, into its limit, where the controller must
/// hold it while the task pulls on (its last 0.3 rad are out of that
/// joint's reach). Waypoints every 0.1 rad, rest to rest. Sets `joint`.
TaskSpec limit_task(const RobotModel& m, int& joint) {
  KinematicsData kin(m);
  compute_pose(m, kin, m.home());
  const Vector3 p0 = kin.p;
  const Matrix3 R0 = kin.R;
  const JointLimits& L = m.limits();
  double best = std::numeric_limits<double>::infinity(), goal = 0.0;
  joint = -1;
  for (int j = 0; j < m.nv(); ++j)
    for (const double lim : {L.q_min[j], L.q_max[j]}) {
      if (!std::isfinite(lim)) continue;
      const double d = std::abs(lim - m.home()[j]);
      Vector q = m.home();
      q[j] = lim;
      compute_pose(m, kin, q);
      if ((kin.p - p0).norm() < 0.05 || d >= best) continue;
      best = d;
      goal = lim + (lim > m.home()[j] ? 0.3 : -0.3);
      joint = j;
    }
  if (joint < 0) return {};
  const double start = m.home()[joint];
  const int n = static_cast<int>(std::ceil(std::abs(goal - start) / 0.1));
  std::vector<Waypoint> w(static_cast<std::size_t>(n) + 1);
  Vector q = m.home();
  for (int i = 0; i <= n; ++i) {
    q[joint] = start + (goal - start) * i / n;
    compute_pose(m, kin, q);
    w[static_cast<std::size_t>(i)].p = kin.p - p0;  // offsets from the start, world axes
    w[static_cast<std::size_t>(i)].R = kin.R * R0.transpose();
  }
  TaskSpec t;
  t.name = "into_limit";
  t.frame = TaskFrame::Start;
  t.path = make_waypoint_trajectory(w, 0.3, 0.6);
  TaskPhase ph;
  ph.t_end = t.path->duration();
  ph.t_motion_end = ph.t_end;
  t.phases = {ph};
  return t;
}

using Param =
    std::tuple<std::string, ControllerKind, int /*disturbance*/, bool /*limit task*/, PlantKind>;

class TrueLimits : public ::testing::TestWithParam<Param> {};

TEST_P(TrueLimits, HoldOnTheTrueStateWithNoTorqueAboveItsLimit) {
  const auto& [name, kind, di, into_limit, plant] = GetParam();
  const RobotModel& model = robot(name);
  const Disturbance& d = kDisturbances[static_cast<std::size_t>(di)];
  int joint = -1;
  const TaskSpec task = into_limit ? limit_task(model, joint) : load_task("tasks/spiral.yaml");
  if (into_limit) {
    ASSERT_GE(joint, 0) << "no joint limit to drive into";
  }
  RunOptions opt;
  opt.controller = kind;
  opt.plant = plant;
  opt.disturbances.command_delay = d.delay;
  opt.disturbances.position_noise = d.noise_q;
  opt.disturbances.velocity_noise = d.noise_v;
  opt.settings.arm.velocity_source = d.source;
  if (into_limit) opt.settle_time = 1.0;  // hold at the limit while the task pulls
  // hqp with the limit margin off (horizon 1, no margin) follows the task
  // greedily into the limit, so the limit itself is tested under every
  // disturbance; with the default margin hqp too keeps clear of it through
  // the arm's redundancy, and the limit would go untested.
  if (into_limit && kind == ControllerKind::Hqp) opt.settings.limit_margin.fraction = 0.0;
  const RunResult r = run_closed_loop(model, task, opt);
  const RunSummary& s = r.summary;

  EXPECT_TRUE(s.ran_to_end);
  EXPECT_FALSE(s.plant_diverged);
  EXPECT_EQ(s.violations.position, 0) << "worst " << s.violations.worst_position << " rad";
  EXPECT_EQ(s.violations.velocity, 0) << "worst " << s.violations.worst_velocity << " rad/s";
  EXPECT_EQ(s.violations.acceleration, 0);

  // The true state, from the log, against the robot's own limits; and the
  // task into the limit did bring its joint there.
  const auto col = [&r](const std::string& c) {
    for (std::size_t i = 0; i < r.log.columns.size(); ++i)
      if (r.log.columns[i] == c) return static_cast<int>(i);
    ADD_FAILURE() << "no log column " << c;
    return 0;
  };
  const JointLimits& L = model.limits();
  double closest = std::numeric_limits<double>::infinity();
  int closest_joint = -1;
  for (int k = 0; k < r.log.steps; ++k)
    for (int j = 0; j < model.nv(); ++j) {
      const double q = r.log.data(k, col("q_" + std::to_string(j)));
      ASSERT_LE(q, L.q_max[j] + 1e-6) << "step " << k << " joint " << j;
      ASSERT_GE(q, L.q_min[j] - 1e-6) << "step " << k << " joint " << j;
      const double gap = std::min(L.q_max[j] - q, q - L.q_min[j]);
      if (gap < closest) {
        closest = gap;
        closest_joint = j;
      }
    }
  // hqp without the margin does reach the limit: the task does test it.
  // hmpc and mpc (and hqp with its default margin) may keep away from it
  // through redundancy, which is allowed.
  if (into_limit && kind == ControllerKind::Hqp) {
    EXPECT_LT(closest, 0.02) << "no joint neared its limit (the task aims at joint " << joint
                             << ")";
  }

  if (plant == PlantKind::Mujoco) {
    EXPECT_LE(s.torque_max_ratio, 1.0);
    for (int k = 0; k < r.log.steps; ++k)
      for (int j = 0; j < model.nv(); ++j)
        ASSERT_LE(std::abs(r.log.data(k, col("tau_" + std::to_string(j)))),
                  s.effort_limit[j] * (1 + 1e-12))
            << "step " << k << " joint " << j;
  }
  std::printf(
      "[ limits   ] %-6s %-4s %-11s %-10s %-9s  |ep| median %8.3f mm  closest %.2e rad  "
      "(joint %d)  torque ratio %.3f  fallbacks %d\n",
      name.c_str(), to_string(kind), d.name, into_limit ? "into_limit" : "spiral", to_string(plant),
      1e3 * s.position_error[3].median, closest, closest_joint, s.torque_max_ratio, s.fallbacks);
}

std::string param_name(const ::testing::TestParamInfo<Param>& info) {
  const auto& [name, kind, di, into_limit, plant] = info.param;
  return name + "_" + to_string(kind) + "_" + kDisturbances[static_cast<std::size_t>(di)].name +
         (into_limit ? "_into_limit_" : "_spiral_") + to_string(plant);
}

INSTANTIATE_TEST_SUITE_P(
    EveryArmControllerDisturbanceTaskPlant, TrueLimits,
    ::testing::Combine(::testing::ValuesIn(kRobots),
                       ::testing::Values(ControllerKind::Hmpc, ControllerKind::Mpc,
                                         ControllerKind::Hqp),
                       ::testing::Values(0, 1, 2, 3), ::testing::Bool(),
                       ::testing::Values(PlantKind::Kinematic, PlantKind::Mujoco)),
    param_name);

}  // namespace
