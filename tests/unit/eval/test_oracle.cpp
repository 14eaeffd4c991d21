// The oracle (hmpc/eval/oracle.hpp) against answers known in closed form,
// against its own constraints, and against the controllers it bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "hmpc/eval/oracle.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/kinematics.hpp"

using namespace hmpc;

namespace {

constexpr double kLink = 0.5;  // m, the one-joint arm's link

/// One revolute joint about world z, its ee kLink m out along the link.
RobotModel one_joint_arm(double q_lo, double q_hi) {
  RobotDescription d;
  d.name = "one_joint";
  d.urdf_xml = R"(<?xml version="1.0"?>
<robot name="one_joint">
  <link name="base"/>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool"/>
  <joint name="yaw" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit effort="10" lower="-3" upper="3" velocity="1"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="arm"/><child link="tool"/><origin xyz="0.5 0 0"/>
  </joint>
</robot>)";
  d.ee_frame = "tool";
  d.home = Vector::Zero(1);
  d.limit_position_each = {{q_lo, q_hi}};
  d.limit_velocity_each = {1.0};
  d.limit_acceleration_each = {0.5};
  return RobotModel(d);
}

/// The ee path of the joint motion phi(t) = amplitude sin^2(pi t / T),
/// relative to the start pose: out and back, at rest at both ends.
class SwingPath final : public Trajectory {
 public:
  SwingPath(double amplitude, double T) : amp_(amplitude), T_(T) {}
  double duration() const override { return T_; }
  static double angle(double amp, double T, double t) {
    const double c = std::clamp(t, 0.0, T);
    return amp * std::pow(std::sin(M_PI * c / T), 2);
  }
  void sample(double t, TaskSample& out) const override {
    const double phi = angle(amp_, T_, t);
    out.p = Vector3(kLink * std::cos(phi) - kLink, kLink * std::sin(phi), 0.0);
    out.v.setZero();  // the oracle reads poses only
    out.a.setZero();
    out.R = Eigen::AngleAxisd(phi, Vector3::UnitZ()).toRotationMatrix();
    out.w.setZero();
    out.dw.setZero();
    out.phase = 0;
  }

 private:
  double amp_, T_;
};

TaskSpec swing_task(double amplitude, double T) {
  TaskSpec t;
  t.name = "swing";
  t.path = std::make_shared<SwingPath>(amplitude, T);
  TaskPhase ph;
  ph.t_begin = 0;
  ph.t_end = ph.t_motion_end = T;
  t.phases = {ph};
  return t;
}

/// A quarter of the shipped spiral's length: 601 steps.
TaskSpec short_spiral() {
  return parse_task(
      "priorities: {high: [x, y, z], low: [rx, ry, rz]}\n"
      "spiral: {radius: 0.08, pitch: 0.04, turns: 0.5, axis: [0, 0, 1], duration: 6}\n",
      "short_spiral.yaml");
}

RunOptions oracle_options() {
  RunOptions opt;
  opt.replay_oracle = true;
  return opt;
}

}  // namespace

TEST(Oracle, TracksAFeasibleSwingExactly) {
  // The swing stays inside the limits and under the velocity and
  // acceleration limits (peak 0.47 rad/s, 0.37 rad/s^2): zero is achievable.
  const RobotModel model = one_joint_arm(-1.0, 1.5);
  const RunResult r = run_closed_loop(model, swing_task(1.2, 8.0), oracle_options());
  ASSERT_TRUE(r.summary.oracle.has_value());
  EXPECT_TRUE(r.summary.completed);
  EXPECT_LT(r.summary.position_error[3].max, 1e-5);  // 10 um against the 10 mm tolerance
  EXPECT_EQ(r.summary.violations.total(), 0);
  EXPECT_LT(r.summary.oracle->cost, 1e-6 * r.summary.oracle->initial_cost);
}

TEST(Oracle, SitsAtAOneSidedLimitAtTheNearestReachablePoint) {
  // The swing goes to 1.2 rad, the joint stops at 0.6: while the reference
  // lies beyond 1.0 rad the best point of the reachable arc is its end, at
  // the chord 2 L sin((phi - 0.6) / 2) from the reference. (Before the
  // limit there is no closed form: the least-squares optimum starts to lag
  // early, to spread the braking's error.)
  const double q_hi = 0.6, amp = 1.2, T = 8.0;
  const RobotModel model = one_joint_arm(-1.0, q_hi);
  const RunResult r = run_closed_loop(model, swing_task(amp, T), oracle_options());
  EXPECT_EQ(r.summary.violations.total(), 0);
  const auto& cols = r.log.columns;
  const auto col = [&](const std::string& name) {
    return static_cast<Eigen::Index>(std::find(cols.begin(), cols.end(), name) - cols.begin());
  };
  const Eigen::Index ct = col("t"), cq = col("q_0"), cx = col("ep_x"), cy = col("ep_y"),
                     cz = col("ep_z");
  int checked = 0;
  for (Eigen::Index k = 0; k < r.log.data.rows(); ++k) {
    const double t = r.log.data(k, ct);
    const double phi = SwingPath::angle(amp, T, t);
    const double err = Vector3(r.log.data(k, cx), r.log.data(k, cy), r.log.data(k, cz)).norm();
    EXPECT_LE(r.log.data(k, cq), q_hi + 1e-12);
    if (phi > 1.0) {
      EXPECT_NEAR(r.log.data(k, cq), q_hi, 1e-6) << "t = " << t;
      EXPECT_NEAR(err, 2 * kLink * std::sin((phi - q_hi) / 2), 1e-6) << "t = " << t;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_FALSE(r.summary.completed);  // errors of up to 0.3 m
}

TEST(Oracle, ThePlanKeepsEveryLimitAndTheReplayIsThePlan) {
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskSpec task = short_spiral();
  const TaskReference ref = home_anchored_reference(model, task);
  const int steps = 601;
  const TrajectoryPlan plan = plan_oracle(model, ref, model.limits(), 0.01, steps);
  ASSERT_EQ(plan.q.cols(), steps);
  const JointLimits& L = model.limits();
  for (int k = 0; k < steps; ++k) {
    EXPECT_TRUE((plan.q.col(k).array() >= L.q_min.array()).all());
    EXPECT_TRUE((plan.q.col(k).array() <= L.q_max.array()).all());
    EXPECT_TRUE((plan.v.col(k).cwiseAbs().array() <= L.v_max.array()).all());
    EXPECT_TRUE((plan.a.col(k).cwiseAbs().array() <= L.a_max.array()).all());
  }
  EXPECT_LE(plan.info.cost, plan.info.initial_cost);
  EXPECT_GT(plan.info.accepted, 0);

  RunOptions opt = oracle_options();
  const RunResult r = run_closed_loop(model, task, opt);
  ASSERT_EQ(r.log.data.rows(), steps);
  const auto& cols = r.log.columns;
  const Eigen::Index q0 = std::find(cols.begin(), cols.end(), "q_0") - cols.begin();
  for (int k = 0; k < steps; ++k)
    for (int j = 0; j < model.nv(); ++j)
      ASSERT_NEAR(r.log.data(k, q0 + j), plan.q(j, k), 1e-12) << "step " << k << " joint " << j;
  EXPECT_TRUE(r.summary.completed);
  EXPECT_EQ(r.summary.fallbacks, 0);
}

TEST(Oracle, NoControllerTracksBetterThanTheOracle) {
  // The oracle's cost is the sum over steps of the squared high-priority
  // error (in units of the completion tolerance) and a vanishing
  // acceleration term: every controller's run is a feasible candidate.
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskSpec task = short_spiral();
  RunOptions opt = oracle_options();
  const RunResult o = run_closed_loop(model, task, opt);
  const auto sum_sq = [](const RunResult& r) {
    return std::pow(r.summary.position_error[3].rms, 2);
  };
  for (ControllerKind kind : {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp}) {
    SCOPED_TRACE(to_string(kind));
    opt.controller = kind;
    const RunResult c = run_closed_loop(model, task, opt);
    EXPECT_LE(sum_sq(o), sum_sq(c) * (1 + 1e-6));
  }
}

TEST(Oracle, RefusesWhatItCannotPlan) {
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskSpec task = load_task("tasks/spiral.yaml");
  RunOptions opt = oracle_options();
  opt.plant = PlantKind::Mujoco;
  EXPECT_THROW(run_closed_loop(model, task, opt), std::invalid_argument);
  opt.plant = PlantKind::Kinematic;
  opt.disturbances.command_delay = true;
  EXPECT_THROW(run_closed_loop(model, task, opt), std::invalid_argument);
  opt.disturbances.command_delay = false;
  opt.oracle.trust_region = -1;
  EXPECT_THROW(opt.validate(), std::invalid_argument);
  opt.oracle = {};
  opt.oracle.acceleration_weight = 0;
  EXPECT_THROW(opt.validate(), std::invalid_argument);
  // The oracle is an evaluation, not a controller kind.
  EXPECT_THROW(controller_kind_from_string("oracle"), std::invalid_argument);
  const TaskReference ref = home_anchored_reference(model, task);
  EXPECT_THROW(plan_oracle(model, ref, model.limits(), 0.01, 1), std::invalid_argument);
  // 1e6 steps of a 6-joint arm: about 5.5 GiB of factorisation, refused before allocating.
  EXPECT_THROW(plan_oracle(model, ref, model.limits(), 0.01, 1000000), std::invalid_argument);
  JointLimits shifted = model.limits();
  shifted.q_min = model.home().array() + 0.1;
  shifted.q_max = model.home().array() + 0.2;
  EXPECT_THROW(plan_oracle(model, ref, shifted, 0.01, 10), std::invalid_argument);
}
