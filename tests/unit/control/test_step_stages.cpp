// The step's stage timings (StepTimings) account for the step: every stage
// is non-negative, they sum to the total, each controller charges only the
// stages it runs, and a step that ends early (a rejected state, a failed
// level) still accounts for its whole time. No assertion on how long
// anything takes (that is for the benchmarks).
#include <gtest/gtest.h>

#include <limits>
#include <memory>

#include "hmpc/control/controller.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/robot/kinematics.hpp"

using namespace hmpc;

namespace {
TaskSpec spiral() {
  TaskSpec t;
  t.name = "spiral";
  t.path = make_spiral_trajectory(SpiralSpec{});
  TaskPhase ph;
  ph.t_end = ph.t_motion_end = t.path->duration();
  t.phases = {ph};
  return t;
}

double sum(const StepTimings& s) {
  return s.planning + s.nominal + s.linearisation + s.priority + s.low_level + s.command;
}

/// The stages sum to the total, up to rounding of the summed durations.
void expect_accounted(const StepTimings& t) {
  EXPECT_GT(t.total, 0.0);
  EXPECT_NEAR(sum(t), t.total, 1e-9 * (1.0 + t.total));
}

/// A QP solver that never solves: every level fails numerically.
class FailingSolver final : public QpSolver {
 public:
  void setup(int n, int m, const QpSettings&) override {
    n_ = n;
    m_ = m;
  }
  QpStatus solve(const QpProblem&, QpResult&) noexcept override { return QpStatus::NumericalError; }
  void reset() noexcept override {}
  QpBackend backend() const override { return QpBackend::DualActiveSet; }
};

/// Robot D with the spiral anchored at its home pose.
struct Fixture {
  RobotModel model = load_robot("robots/D.yaml");
  int nv = model.nv();
  TaskReference ref = anchored(model);
  static TaskReference anchored(const RobotModel& m) {
    KinematicsData kin(m);
    compute_kinematics(m, kin, m.home(), Vector::Zero(m.nv()));
    return TaskReference(spiral(), kin.p, kin.R);
  }
};

/// Steps `kind` on the spiral from home for `steps` periods (integrating
/// the command exactly) and returns the timings of each step.
std::vector<StepTimings> step_timings(ControllerKind kind, const ControllerSettings& s, int steps,
                                      ControlStatus expected = ControlStatus::Ok) {
  const Fixture f;
  const RobotModel& model = f.model;
  const int nv = f.nv;
  const TaskReference& ref = f.ref;
  auto c = make_controller(kind, model, s);
  ControlOutput out;
  out.qddot = Vector::Zero(nv);
  Vector q = model.home(), v = Vector::Zero(nv);
  std::vector<StepTimings> t;
  for (int k = 0; k < steps; ++k) {
    out.timings.total = -1.0;
    c->step(k * s.dt, q, v, ref, out);
    EXPECT_EQ(out.status, expected) << "step " << k;
    t.push_back(out.timings);
    q += s.dt * v + 0.5 * s.dt * s.dt * out.qddot;
    v += s.dt * out.qddot;
  }
  return t;
}
}  // namespace

TEST(StepStages, StagesAreNonNegativeAndSumToAtMostTheTotal) {
  for (ControllerKind kind : {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp}) {
    SCOPED_TRACE(to_string(kind));
    for (const StepTimings& t : step_timings(kind, ControllerSettings{}, 50)) {
      for (double x : {t.planning, t.nominal, t.linearisation, t.priority, t.low_level, t.command})
        EXPECT_GE(x, 0.0);
      expect_accounted(t);
      EXPECT_GT(t.planning, 0.0);  // the planner is on by default and samples its plan every step
      EXPECT_GT(t.linearisation, 0.0);  // every controller evaluates the kinematics
      EXPECT_GT(t.command, 0.0);
      if (kind == ControllerKind::Mpc) {
        // One QP: charged to the nominal stage; no priority, no low level.
        EXPECT_GT(t.nominal, 0.0);
        EXPECT_EQ(t.priority, 0.0);
        EXPECT_EQ(t.low_level, 0.0);
      } else {
        EXPECT_GT(t.priority, 0.0);
        EXPECT_GT(t.low_level, 0.0);
      }
    }
  }
}

// With the planner off, no step is charged to it.
TEST(StepStages, WithThePlannerOffNothingIsChargedToPlanning) {
  ControllerSettings s;
  s.planner.horizon = 0.0;
  for (ControllerKind kind : {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp}) {
    SCOPED_TRACE(to_string(kind));
    for (const StepTimings& t : step_timings(kind, s, 20)) {
      expect_accounted(t);
      EXPECT_EQ(t.planning, 0.0);
    }
  }
}

// hmpc's high level alone (HierarchyMode::HighLevelOnly): the nominal stage is the step,
// no priority targets, no low level.
TEST(StepStages, TheHighLevelAloneIsTheNominalStage) {
  ControllerSettings s;
  s.hierarchy.mode = HierarchyMode::HighLevelOnly;
  for (const StepTimings& t : step_timings(ControllerKind::Hmpc, s, 20)) {
    expect_accounted(t);
    EXPECT_GT(t.nominal, 0.0);
    EXPECT_EQ(t.priority, 0.0);
    EXPECT_EQ(t.low_level, 0.0);
  }
}

// Every level failing: each step brakes after its first QP, and its time is
// charged to the stage that QP belongs to (nominal), none lost.
TEST(StepStages, AFailedStepStillAccountsForItsTime) {
  const Fixture f;
  const RobotModel& model = f.model;
  const int nv = f.nv;
  const TaskReference& ref = f.ref;
  for (ControllerKind kind : {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp}) {
    SCOPED_TRACE(to_string(kind));
    auto c = make_controller(kind, model, ControllerSettings{},
                             QpSolverFactory([] { return std::make_unique<FailingSolver>(); }));
    ControlOutput out;
    out.qddot = Vector::Zero(nv);
    for (int k = 0; k < 5; ++k) {
      out.timings.total = -1.0;
      c->step(k * 0.01, model.home(), Vector::Zero(nv), ref, out);
      EXPECT_EQ(out.status, ControlStatus::Fallback);
      expect_accounted(out.timings);
      EXPECT_GT(out.timings.nominal, 0.0);
      EXPECT_EQ(out.timings.low_level, 0.0);
    }
  }
}

// A state the controller must reject: its validation is all the step did
// (the linearisation stage), and the total accounts for it.
TEST(StepStages, ARejectedStateIsAccountedFor) {
  const Fixture f;
  const RobotModel& model = f.model;
  const int nv = f.nv;
  const TaskReference& ref = f.ref;
  auto c = make_controller(ControllerKind::Hmpc, model, ControllerSettings{});
  ControlOutput out;
  out.qddot = Vector::Zero(nv);
  Vector q = model.home();
  q[0] = std::numeric_limits<double>::quiet_NaN();
  out.timings.total = -1.0;
  c->step(0.0, q, Vector::Zero(nv), ref, out);
  EXPECT_EQ(out.status, ControlStatus::RejectedState);
  expect_accounted(out.timings);
  EXPECT_EQ(out.timings.linearisation, out.timings.total);
}
