// hmpc on the MuJoCo plant through the closed-loop driver: robot D tracks
// the shipped spiral (30 s) with an exact-model feed-forward, inside its
// torque limits; with model error and a payload it stays inside them too.
// Also prints how fast the loop runs against real time (measured, not
// asserted: bench/ has the benchmark).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "hmpc/eval/run.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"

using namespace hmpc;

namespace {

RunResult run(const char* robot, PlantKind plant, const PlantOptions& disturbances = {}) {
  const RobotModel model = load_robot(robot);
  RunOptions opt;
  opt.plant = plant;
  opt.disturbances = disturbances;
  const auto t0 = std::chrono::steady_clock::now();
  RunResult r = run_closed_loop(model, load_task("tasks/spiral.yaml"), opt);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const RunSummary& s = r.summary;
  std::printf(
      "[ loop     ] %s %s: median %.1f um, max %.1f um, max |tau|/limit %.3f (demanded %.3f), "
      "clamps %ld, fallbacks %d; %.1f s simulated in %.2f s wall: %.0fx real time\n",
      robot, s.plant.c_str(), 1e6 * s.position_error[3].median, 1e6 * s.position_error[3].max,
      s.torque_max_ratio, s.torque_max_demanded_ratio, s.torque_clamps, s.fallbacks, s.steps * s.dt,
      wall, s.steps * s.dt / wall);
  return r;
}

}  // namespace

TEST(MujocoClosedLoop, HmpcOnDTracksTheSpiralUnderOneMillimetre) {
  const RunResult r = run("robots/D.yaml", PlantKind::Mujoco);
  const RunSummary& s = r.summary;
  EXPECT_EQ(s.plant, "mujoco");
  EXPECT_FALSE(s.plant_diverged);
  EXPECT_TRUE(s.ran_to_end);
  EXPECT_EQ(s.steps, 3001);
  EXPECT_LT(s.position_error[3].median, 1e-3);
  EXPECT_LT(s.position_error[3].max, 5e-3);
  EXPECT_LE(s.torque_max_ratio, 1.0);
  EXPECT_GT(s.torque_max_ratio, 0.0);  // the servo did work against gravity
  EXPECT_EQ(s.torque_clamps, 0);
  EXPECT_EQ(s.violations.total(), 0);
  // The log carries the torques, one column per joint.
  int tau_columns = 0;
  for (const auto& c : r.log.columns) tau_columns += c.rfind("tau_", 0) == 0;
  EXPECT_EQ(tau_columns, 6);
  const RunResult k = run("robots/D.yaml", PlantKind::Kinematic);
  EXPECT_EQ(k.summary.plant, "kinematic");
  for (const auto& c : k.log.columns) EXPECT_NE(c.rfind("tau_", 0), 0u) << c;
}

TEST(MujocoClosedLoop, HmpcOnDWithModelErrorAndPayloadStaysInsideTheTorqueLimits) {
  PlantOptions o;
  o.model_error = 0.2;
  o.payload = 1.0;
  const RunResult r = run("robots/D.yaml", PlantKind::Mujoco, o);
  const RunSummary& s = r.summary;
  EXPECT_FALSE(s.plant_diverged);
  EXPECT_TRUE(s.ran_to_end);
  EXPECT_LE(s.torque_max_ratio, 1.0);
  EXPECT_EQ(s.violations.total(), 0);
  EXPECT_DOUBLE_EQ(s.disturbances.model_error, 0.2);
  EXPECT_DOUBLE_EQ(s.disturbances.payload, 1.0);
}
