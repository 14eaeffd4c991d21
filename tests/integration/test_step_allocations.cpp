// Heap allocations of whole closed-loop runs, step by step, for every
// controller. Counted by replacing the global operator new and malloc in
// this binary (support/counting_new.hpp). With the default (dual
// active-set) backend a control step after the first allocates nothing;
// qpOASES 3.2 and ProxSuite 0.8 allocate inside their own solves
// (docs/qp.md, "Allocations"), which two tests pin down so that a change in
// either direction is noticed.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <utility>

#include "control/planner.hpp"
#include "hmpc/control/controller.hpp"
#include "hmpc/control/safety.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/sim/simulator.hpp"
#include "hmpc/task/trajectory.hpp"
#include "support/counting_new.hpp"

using hmpc::testing::g_allocations;
using hmpc::testing::g_counting;

using namespace hmpc;

namespace {

struct LoopCount {
  long allocations = 0;  ///< over steps 1..end (step 0 excluded)
  int steps = 0, ok = 0, degraded = 0;
  long qp_iterations = 0;
};

/// Closed loop (controller -> simulator) over the whole shipped spiral (30 s,
/// 3001 steps), or its first `max_steps`; counts the allocations of every
/// step after the first.
LoopCount run_counted(const char* robot, ControllerKind kind, QpBackend backend,
                      int max_steps = 1 << 30,
                      const ControllerSettings& settings = ControllerSettings{}) {
  const RobotModel model = load_robot(std::string("robots/") + robot + ".yaml");
  const int nv = model.nv();
  KinematicsData kin(model);
  compute_kinematics(model, kin, model.home(), Vector::Zero(nv));
  const TaskReference reference(load_task("tasks/spiral.yaml"), kin.p, kin.R);
  auto controller = make_controller(kind, model, settings, backend);
  Simulator sim(model.home(), Vector::Zero(nv), settings.dt);
  ControlOutput out;
  out.qddot = Vector::Zero(nv);
  LoopCount c;
  const int steps = std::min(
      max_steps, static_cast<int>(std::ceil(reference.duration() / settings.dt - 1e-9)) + 1);
  for (int k = 0; k < steps; ++k) {
    if (k == 1) {
      g_allocations = 0;
      g_counting = true;
    }
    controller->step(k * settings.dt, sim.measured_q(), sim.measured_v(), reference, out);
    sim.step(out.qddot);
    if (k >= 1) {
      ++c.steps;
      c.ok += out.status == ControlStatus::Ok;
      c.degraded += out.status == ControlStatus::Degraded;
      c.qp_iterations += out.qp_iterations;
    }
  }
  g_counting = false;
  c.allocations = g_allocations.load();
  return c;
}

struct Case {
  const char* robot;
  ControllerKind kind;
};

}  // namespace

TEST(StepAllocations, DefaultBackendEveryControllerEveryArmAllocatesNothingAfterTheFirstStep) {
  // The default backend is hmpc's own dual active-set solver: whole spiral
  // runs (3001 steps) of every controller on the 4- to 7-DoF shipped arms,
  // every step solved (no fallback path hiding in the count).
  ASSERT_EQ(kDefaultQpBackend, QpBackend::DualActiveSet);
  ASSERT_EQ(RunOptions{}.backend, kDefaultQpBackend);
  for (const char* robot : {"A", "B", "D", "panda"})
    for (ControllerKind kind : {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp}) {
      const LoopCount c = run_counted(robot, kind, kDefaultQpBackend);
      SCOPED_TRACE(std::string(robot) + " " + to_string(kind));
      EXPECT_EQ(c.steps, 3000);  // steps 1..3000 are counted
      // Every step solved (Ok = every level's QP Solved; a warm-started mpc
      // QP may need no working-set change at all, so iterations prove nothing).
      EXPECT_EQ(c.ok, c.steps);
      EXPECT_EQ(c.allocations, 0) << "allocations over " << c.steps << " steps";
    }
}

TEST(StepAllocations, ThePlannerReplansWithoutAllocatingFromItsFirstUpdate) {
  // The planner alone (planner_horizon 3 s, its other settings the
  // defaults), counted from its first update(): 301 replannings (every
  // planner_period of the 30 s spiral, each an SCP of up to
  // planner_iterations interior-point subproblems), the state moved along
  // the plan between them, on 4- to 7-DoF arms; in both modes (sliced: its
  // work() after every update(), the first plan in effect after its
  // latency; from both starts).
  struct Mode {
    PlannerMode mode;
    PlanStartMode start;
  };
  for (const Mode m : {Mode{PlannerMode::InStep, PlanStartMode::State},
                       Mode{PlannerMode::Sliced, PlanStartMode::State},
                       Mode{PlannerMode::Sliced, PlanStartMode::Prediction}})
    for (const char* robot : {"A", "D", "panda"}) {
      ControllerSettings settings;
      settings.planner.horizon = 3.0;
      settings.planner.mode = m.mode;
      settings.planner.start = m.start;
      const RobotModel model = load_robot(std::string("robots/") + robot + ".yaml");
      const JointLimits limits = controller_limits(model.limits(), settings);
      KinematicsData kin(model);
      compute_kinematics(model, kin, model.home(), Vector::Zero(model.nv()));
      const TaskReference reference(load_task("tasks/spiral.yaml"), kin.p, kin.R);
      detail::Planner planner(model, limits, settings, std::max(settings.N_h, settings.N_l));
      ASSERT_TRUE(planner.enabled());
      Vector q = model.home(), v = Vector::Zero(model.nv());
      int valid = 0;
      g_allocations = 0;
      g_counting = true;
      for (int k = 0; k <= 3000; ++k) {
        planner.update(k * settings.dt, q, v, reference);
        if (planner.targets().valid) {
          ++valid;
          q = planner.targets().q.col(0);
          v = planner.targets().v.col(0);
        }
        planner.work(reference);
      }
      g_counting = false;
      SCOPED_TRACE(std::string(robot) + " " + to_string(m.mode) + " " + to_string(m.start));
      EXPECT_EQ(planner.replannings(), 301);
      // Sliced: no plan before the first one's handover, latency() periods in.
      const int latency = planner.latency();
      EXPECT_EQ(latency, m.mode == PlannerMode::Sliced ? 10 : 0);
      EXPECT_EQ(valid, 3001 - latency);
      EXPECT_EQ(g_allocations.load(), 0) << "allocations over 3001 updates";
    }
}

TEST(StepAllocations, ControllersWithThePlannerAllocateNothingAfterTheFirstStep) {
  // The same with the planner inside every controller, whole spiral runs,
  // in both modes.
  ControllerSettings settings;
  settings.planner.horizon = 3.0;
  for (const PlannerMode mode : {PlannerMode::InStep, PlannerMode::Sliced}) {
    settings.planner.mode = mode;
    for (const char* robot : {"A", "D", "panda"})
      for (ControllerKind kind : {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp}) {
        const LoopCount c = run_counted(robot, kind, kDefaultQpBackend, 1 << 30, settings);
        SCOPED_TRACE(std::string(robot) + " " + to_string(kind) + " " + to_string(mode));
        EXPECT_EQ(c.steps, 3000);
        EXPECT_EQ(c.ok, c.steps);  // step_degrade off: no step degrades
        EXPECT_EQ(c.allocations, 0) << "allocations over " << c.steps << " steps";
      }
  }
}

TEST(StepAllocations, DegradedStepsAllocateNothing) {
  // A budget no step keeps (1e-6 periods): the steps take the budget's
  // paths (the last plan's command, braking, the QPs stopped at the
  // deadline, the planner's slice deferred), 1000 steps with the planner.
  ControllerSettings settings;
  settings.deadline.budget = 1e-6;
  settings.deadline.degrade = true;
  settings.planner.mode = PlannerMode::Sliced;
  for (const char* robot : {"D", "panda"})
    for (ControllerKind kind : {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp}) {
      const LoopCount c = run_counted(robot, kind, kDefaultQpBackend, 1001, settings);
      SCOPED_TRACE(std::string(robot) + " " + to_string(kind));
      EXPECT_EQ(c.steps, 1000);
      EXPECT_GT(c.degraded, 500);
      EXPECT_EQ(c.allocations, 0) << "allocations over " << c.steps << " steps";
    }
}

TEST(StepAllocations, ProxSuiteBackendAllocatesInsideProxSuite) {
  // Whole spiral runs (3001 steps) on the 6-DoF morphology D for every
  // controller; the first 600 steps on the 4- and 7-DoF arms (ProxQP's hmpc
  // step costs milliseconds). ProxSuite 0.8's dense update() copies its
  // vector arguments into fresh Eigen vectors (malloc) at every warm solve,
  // and a cold init() after a failed solve allocates more (docs/qp.md,
  // "Allocations"): the counter must see them, as it sees qpOASES's below.
  // If ProxSuite stops allocating, this fails: then the docs should say so.
  struct Run {
    Case c;
    int steps;
  };
  for (const Run& run :
       {Run{{"D", ControllerKind::Hmpc}, 1 << 30}, Run{{"D", ControllerKind::Mpc}, 1 << 30},
        Run{{"D", ControllerKind::Hqp}, 1 << 30}, Run{{"A", ControllerKind::Hmpc}, 600},
        Run{{"panda", ControllerKind::Hmpc}, 600}}) {
    const Case& cs = run.c;
    const LoopCount c = run_counted(cs.robot, cs.kind, QpBackend::ProxSuite, run.steps);
    SCOPED_TRACE(std::string(cs.robot) + " " + to_string(cs.kind));
    // The loop really solved QPs. ProxQP's low level misses its 1e-8
    // priority rows within the iteration cap on some of hmpc's steps and on
    // many of hqp's (docs/qp.md, "Allocations"): those steps take the
    // fallback path (high level's input, reset, cold ProxQP init next step).
    EXPECT_GT(c.ok, c.steps / 3);
    EXPECT_GT(c.qp_iterations, c.steps);
    // At least one warm update (three copies) per step.
    EXPECT_GE(c.allocations, 3L * c.steps) << "allocations over " << c.steps << " steps";
    std::printf("ProxSuite %s %s: %ld allocations over %d steps (%.1f per step)\n", cs.robot,
                to_string(cs.kind), c.allocations, c.steps,
                static_cast<double>(c.allocations) / std::max(1, c.steps));
  }
}

TEST(StepAllocations, QpOasesBackendAllocatesOnlyInsideTheSolver) {
  // The same loops with qpOASES: its hotstart news Bounds/Constraints copies
  // and temporaries at every solve (docs/performance.md). The counter must
  // see them (this is what the ProxSuite test's zero is compared against):
  // at least one allocation per QP solve, i.e. per step and level.
  for (const Case& cs : {Case{"D", ControllerKind::Hmpc}, Case{"D", ControllerKind::Mpc},
                         Case{"D", ControllerKind::Hqp}}) {
    const LoopCount c = run_counted(cs.robot, cs.kind, QpBackend::QpOases, 300);
    SCOPED_TRACE(std::string(cs.robot) + " " + to_string(cs.kind));
    EXPECT_EQ(c.ok, c.steps);
    EXPECT_GE(c.allocations, c.steps);
    std::printf("qpOASES %s %s: %ld allocations over %d steps (%.1f per step)\n", cs.robot,
                to_string(cs.kind), c.allocations, c.steps,
                static_cast<double>(c.allocations) / std::max(1, c.steps));
  }
}

TEST(StepAllocations, TheClosedLoopDriverOnEitherPlantWithDelayAndNoiseAllocatesNothing) {
  // ClosedLoop::step (controller told the delay and the noise: prediction
  // over the delay, tightened limits) on both plants (the mujoco one with
  // either servo), hmpc and mpc on D, from the measured velocity or the
  // commands' (velocity_source).
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskSpec task = load_task("tasks/spiral.yaml");
  for (const auto& [plant, servo] : {std::pair{PlantKind::Kinematic, ServoProfile::Ideal},
                                     std::pair{PlantKind::Mujoco, ServoProfile::Ideal},
                                     std::pair{PlantKind::Mujoco, ServoProfile::Module}})
    for (const ControllerKind kind : {ControllerKind::Hmpc, ControllerKind::Mpc})
      for (const VelocitySource source : {VelocitySource::Measured, VelocitySource::Command}) {
        RunOptions opt;
        opt.settings.arm.velocity_source = source;
        opt.controller = kind;
        opt.plant = plant;
        opt.servo.profile = servo;
        opt.disturbances.command_delay = true;
        opt.disturbances.position_noise = 1e-4;
        opt.disturbances.velocity_noise = 1e-3;
        ClosedLoop loop(model, task, opt);
        ASSERT_TRUE(loop.settings().arm.command_delay);
        ASSERT_TRUE(loop.step());
        g_allocations = 0;
        g_counting = true;
        int ran = 0;
        for (int k = 1; k < 800 && loop.step(); ++k) ++ran;
        g_counting = false;
        SCOPED_TRACE(std::string(to_string(plant)) + " " + to_string(servo) + " " +
                     to_string(kind) + " " + to_string(source));
        EXPECT_EQ(ran, 799);
        EXPECT_EQ(g_allocations.load(), 0) << "allocations over " << ran << " periods";
      }
}
