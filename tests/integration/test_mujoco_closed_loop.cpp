// hmpc on the MuJoCo plant: robot D tracks the shipped spiral (30 s) with an
// exact-model feed-forward, inside its torque limits. Also prints how fast
// the loop runs against real time (measured, not asserted).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <vector>

#include "hmpc/control/controller.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/sim/plant.hpp"
#include "hmpc/task/trajectory.hpp"

using namespace hmpc;

namespace {

struct LoopResult {
  double median_error = 0, max_error = 0;  ///< |p - p_ref| of the true state, m
  double max_torque_ratio = 0;
  long clamps = 0;
  int steps = 0, fallbacks = 0, diverged = 0;
  double wall_s = 0, plant_s = 0;  ///< whole loop, and inside plant.step()
  double cpu_s = 0;                ///< process CPU time of the whole loop
  double duration = 0;             ///< simulated, s
};

LoopResult run(const char* robot, ControllerKind kind, PlantKind plant_kind,
               const PlantOptions& options = {}) {
  const RobotModel model = RobotModel::from_file(robot);
  const ControllerSettings settings;
  KinematicsData kin(model);
  compute_kinematics(model, kin, model.home(), Vector::Zero(model.nv()));
  const TaskReference reference(load_task("tasks/spiral.yaml"), kin.p, kin.R);
  auto controller = make_controller(kind, model, settings);
  auto plant = make_plant(plant_kind, model, settings.dt, options);
  ControlOutput out;
  out.qddot = Vector::Zero(model.nv());
  TaskSample ref;
  const int steps = static_cast<int>(std::ceil(reference.duration() / settings.dt - 1e-9)) + 1;
  std::vector<double> errors;
  errors.reserve(steps);
  LoopResult r;
  using clock = std::chrono::steady_clock;
  const std::clock_t c0 = std::clock();
  const auto t0 = clock::now();
  clock::duration in_plant{};
  for (int k = 0; k < steps; ++k) {
    const double t = k * settings.dt;
    compute_pose(model, kin, plant->q());
    reference.sample(t, ref);
    errors.push_back((kin.p - ref.p).norm());
    controller->step(t, plant->measured_q(), plant->measured_v(), reference, out);
    if (out.status == ControlStatus::Fallback) ++r.fallbacks;
    const auto p0 = clock::now();
    const PlantStatus s = plant->step(out.qddot);
    in_plant += clock::now() - p0;
    if (s == PlantStatus::Diverged) {
      ++r.diverged;
      break;
    }
    r.max_torque_ratio = std::max(r.max_torque_ratio, plant->torque_ratio());
    ++r.steps;
  }
  r.wall_s = std::chrono::duration<double>(clock::now() - t0).count();
  r.cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  r.plant_s = std::chrono::duration<double>(in_plant).count();
  r.duration = r.steps * settings.dt;
  r.clamps = plant->clamp_count();
  r.max_error = *std::max_element(errors.begin(), errors.end());
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  r.median_error = errors[errors.size() / 2];
  return r;
}

void print(const char* what, const LoopResult& r) {
  std::printf(
      "[ loop     ] %s: median %.1f um, max %.1f um, max |tau|/limit %.3f, clamps %ld, "
      "fallbacks %d; %.1f s simulated in %.2f s wall (plant %.2f s), %.2f s CPU: %.0fx real "
      "time (wall), %.0fx (CPU)\n",
      what, r.median_error * 1e6, r.max_error * 1e6, r.max_torque_ratio, r.clamps, r.fallbacks,
      r.duration, r.wall_s, r.plant_s, r.cpu_s, r.duration / r.wall_s, r.duration / r.cpu_s);
}

}  // namespace

TEST(MujocoClosedLoop, HmpcOnDTracksTheSpiralUnderOneMillimetre) {
  const LoopResult r = run("robots/D.yaml", ControllerKind::Hmpc, PlantKind::Mujoco);
  print("hmpc D mujoco", r);
  EXPECT_EQ(r.diverged, 0);
  EXPECT_EQ(r.steps, 3001);
  EXPECT_LT(r.median_error, 1e-3);
  EXPECT_LT(r.max_error, 5e-3);
  EXPECT_LE(r.max_torque_ratio, 1.0);
  EXPECT_EQ(r.clamps, 0);
  const LoopResult k = run("robots/D.yaml", ControllerKind::Hmpc, PlantKind::Kinematic);
  print("hmpc D kinematic", k);
}

TEST(MujocoClosedLoop, HmpcOnDWithModelErrorAndPayloadStaysInsideTheTorqueLimits) {
  PlantOptions o;
  o.model_error = 0.2;
  o.payload = 1.0;
  const LoopResult r = run("robots/D.yaml", ControllerKind::Hmpc, PlantKind::Mujoco, o);
  print("hmpc D mujoco, model error 20 % + 1 kg", r);
  EXPECT_EQ(r.diverged, 0);
  EXPECT_EQ(r.steps, 3001);
  EXPECT_LE(r.max_torque_ratio, 1.0);
}
