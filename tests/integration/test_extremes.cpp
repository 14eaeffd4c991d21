// The documented extremes, valid input that must not crash (run under the
// sanitizers too, make sanitize): the largest DoF (RobotBounds::max_dof)
// with the default settings, the horizons N_h and N_l at their maxima, the
// planner horizon at its maximum; and the control step's time base
// (accepts_step_time): a jump or a step back in time is RejectedState, for
// every controller, never an index off the end of an array.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "hmpc/control/controller.hpp"
#include "hmpc/eval/oracle.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/sim/simulator.hpp"
#include "hmpc/task/trajectory.hpp"

using namespace hmpc;

namespace {

/// A modular arm of `dof` joints: (yaw, elbow) pairs, short links, home with
/// every elbow at 0.3 rad (away from the stretched-out singularity).
RobotModel modular_arm(int dof) {
  std::vector<Module> modules;
  Vector home = Vector::Zero(dof);
  for (int i = 0; i < dof; ++i) {
    Module m;
    m.type = i % 2 == 0 ? ModuleType::Yaw : ModuleType::Elbow;
    modules.push_back(m);
    if (i % 2 == 1) home[i] = 0.3;
  }
  Module ee;
  ee.type = ModuleType::EndEffector;
  ee.length = 0.1;
  modules.push_back(ee);
  return RobotModel(describe_modular_robot("arm" + std::to_string(dof), modules, home));
}

TaskReference spiral_from_home(const RobotModel& model) {
  KinematicsData kin(model);
  compute_kinematics(model, kin, model.home(), Vector::Zero(model.nv()));
  return TaskReference(make_spiral_task_for_reach(model.reach()), kin.p, kin.R);
}

/// `steps` closed-loop steps of `kind` from home; every step must be Ok or a
/// documented fallback, with a finite command.
void run_steps(const RobotModel& model, ControllerKind kind, const ControllerSettings& s,
               int steps) {
  const TaskReference reference = spiral_from_home(model);
  auto c = make_controller(kind, model, s);
  Simulator sim(model.home(), Vector::Zero(model.nv()), s.dt);
  ControlOutput out;
  out.qddot = Vector::Zero(model.nv());
  for (int k = 0; k < steps; ++k) {
    const ControlStatus st = c->step(k * s.dt, sim.q(), sim.v(), reference, out);
    ASSERT_NE(st, ControlStatus::RejectedState) << "step " << k;
    ASSERT_TRUE(out.qddot.allFinite()) << "step " << k;
    sim.step(out.qddot);
  }
}

}  // namespace

// RobotBounds::max_dof joints with the default settings (planner on): the
// controllers are built and step (the 14-joint and larger arms crashed in
// the planner pull's Hessian build).
TEST(Extremes, LargestDofWithDefaultSettings) {
  for (const int dof : {14, RobotBounds::max_dof}) {
    SCOPED_TRACE(dof);
    const RobotModel model = modular_arm(dof);
    for (const ControllerKind kind :
         {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp})
      run_steps(model, kind, ControllerSettings{}, 3);
  }
}

// The horizons at their maxima (ControllerSettings::validate's ranges).
TEST(Extremes, HorizonsAtTheirMaxima) {
  const RobotModel model = load_robot("robots/A.yaml");
  ControllerSettings s;
  s.N_h = 200;
  s.N_l = 200;
  for (const ControllerKind kind : {ControllerKind::Hmpc, ControllerKind::Mpc})
    run_steps(model, kind, s, 3);
}

// The planner's look-ahead at its maximum (60 s on 600 knots).
TEST(Extremes, PlannerHorizonAtItsMaximum) {
  const RobotModel model = load_robot("robots/D.yaml");
  ControllerSettings s;
  s.planner.horizon = 60.0;
  s.planner.dt = 0.1;
  s.planner.iterations = 1;
  run_steps(model, ControllerKind::Hmpc, s, 2);
}

namespace {

/// Every controller, the oracle's replay included, on robot D.
std::vector<std::unique_ptr<Controller>> every_controller(const RobotModel& model,
                                                          const TaskReference& reference) {
  std::vector<std::unique_ptr<Controller>> v;
  for (const ControllerKind kind : {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp})
    v.push_back(make_controller(kind, model, ControllerSettings{}));
  TrajectoryPlan plan = plan_oracle(model, reference, model.limits(), 0.01, 20);
  v.push_back(make_oracle_controller(std::move(plan), ControllerSettings{}));
  return v;
}

}  // namespace

// Time runs forward by at most kMaxTimeAdvance per step, within
// +-kMaxStepTime; anything else is RejectedState with a zero command, and
// reset() starts a new time base.
TEST(Extremes, StepTimeOutsideTheAcceptedSpanIsRejected) {
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskReference reference = spiral_from_home(model);
  const Vector q = model.home(), v = Vector::Zero(model.nv());
  const double inf = std::numeric_limits<double>::infinity();
  for (auto& c : every_controller(model, reference)) {
    SCOPED_TRACE(c->name());
    ControlOutput out;
    out.qddot = Vector::Constant(model.nv(), 1.0);
    const auto step = [&](double t) { return c->step(t, q, v, reference, out); };
    // A first step far out of range: rejected, nothing remembered.
    for (const double t : {-1e308, 1e10, inf, -inf, std::nan("")}) {
      EXPECT_EQ(step(t), ControlStatus::RejectedState) << t;
      EXPECT_TRUE(out.qddot.isZero()) << t;
    }
    EXPECT_EQ(step(0.0), ControlStatus::Ok);
    EXPECT_EQ(step(1e10), ControlStatus::RejectedState);  // crashed the planner before
    EXPECT_EQ(step(kMaxTimeAdvance + 1e-3), ControlStatus::RejectedState);
    EXPECT_EQ(step(-0.01), ControlStatus::RejectedState);
    EXPECT_EQ(step(0.0), ControlStatus::Ok);  // the same time again is accepted
    EXPECT_EQ(step(kMaxTimeAdvance), ControlStatus::Ok);
    EXPECT_EQ(step(kMaxTimeAdvance - 1.0), ControlStatus::RejectedState);
    c->reset();
    EXPECT_EQ(step(-5.0), ControlStatus::Ok);  // a new time base
    EXPECT_EQ(step(-4.99), ControlStatus::Ok);
  }
}

TEST(Extremes, AcceptsStepTimeMatchesItsContract) {
  EXPECT_TRUE(accepts_step_time(kMaxStepTime, 0, true));
  EXPECT_FALSE(accepts_step_time(std::nextafter(kMaxStepTime, 2e9), 0, true));
  EXPECT_TRUE(accepts_step_time(-kMaxStepTime, 0, true));
  EXPECT_FALSE(accepts_step_time(std::nan(""), 0, true));
  EXPECT_TRUE(accepts_step_time(1.0, 1.0, false));
  EXPECT_FALSE(accepts_step_time(std::nextafter(1.0, 0.0), 1.0, false));
  EXPECT_TRUE(accepts_step_time(1.0 + kMaxTimeAdvance, 1.0, false));
  EXPECT_FALSE(accepts_step_time(1.0 + kMaxTimeAdvance + 1e-9, 1.0, false));
}
