// The step's stage timings (StepTimings) account for the step: every stage
// is non-negative, they sum to at most the total, each controller charges
// only the stages it runs, and a fallback step still reports them. No
// assertion on how long anything takes (that is for the benchmarks).
#include <gtest/gtest.h>

#include <limits>

#include "hmpc/control/controller.hpp"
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
  return s.nominal + s.linearisation + s.priority + s.low_level + s.command;
}

/// Steps `kind` on the spiral from home for `steps` periods (integrating
/// the command exactly) and returns the timings of each step.
std::vector<StepTimings> step_timings(ControllerKind kind, const ControllerSettings& s,
                                      int steps) {
  const RobotModel model = RobotModel::from_file("robots/D.yaml");
  const int nv = model.nv();
  KinematicsData kin(model);
  compute_kinematics(model, kin, model.home(), Vector::Zero(nv));
  const TaskReference ref(spiral(), kin.p, kin.R);
  auto c = make_controller(kind, model, s);
  ControlOutput out;
  out.qddot = Vector::Zero(nv);
  Vector q = model.home(), v = Vector::Zero(nv);
  std::vector<StepTimings> t;
  for (int k = 0; k < steps; ++k) {
    c->step(k * s.dt, q, v, ref, out);
    EXPECT_EQ(out.status, ControlStatus::Ok) << "step " << k;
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
      for (double x : {t.nominal, t.linearisation, t.priority, t.low_level, t.command})
        EXPECT_GE(x, 0.0);
      EXPECT_GT(t.total, 0.0);
      EXPECT_LE(sum(t), t.total * (1 + 1e-12));
      EXPECT_GT(t.linearisation, 0.0);  // every controller evaluates the kinematics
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

// A state the controller must reject still reports a total (and nothing
// else: no stage ran).
TEST(StepStages, ARejectedStateHasATotalOnly) {
  const RobotModel model = RobotModel::from_file("robots/D.yaml");
  const int nv = model.nv();
  KinematicsData kin(model);
  compute_kinematics(model, kin, model.home(), Vector::Zero(nv));
  const TaskReference ref(spiral(), kin.p, kin.R);
  auto c = make_controller(ControllerKind::Hmpc, model, ControllerSettings{});
  ControlOutput out;
  out.qddot = Vector::Zero(nv);
  Vector q = model.home();
  q[0] = std::numeric_limits<double>::quiet_NaN();
  c->step(0.0, q, Vector::Zero(nv), ref, out);
  EXPECT_EQ(out.status, ControlStatus::RejectedState);
  EXPECT_EQ(sum(out.timings), 0.0);
  EXPECT_GE(out.timings.total, 0.0);
}
