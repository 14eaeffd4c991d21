// Every controller on every shipped robot, same default settings (no
// per-robot tuning): the spiral completes inside the limits, and the paper's
// hierarchy claims hold where they are claimed.
#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <memory>
#include <random>

#include "hmpc/control/controller.hpp"
#include "hmpc/control/safety.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/sim/plant.hpp"

using namespace hmpc;

namespace {
const std::vector<std::string> kRobots = {"A", "B", "C", "D", "E", "ur5", "panda"};

/// One spiral run, cached. `planner`: the default planner on (or off,
/// planner_horizon 0).
const RunSummary& cached_run(const std::string& robot, ControllerKind kind,
                             HierarchyMode mode = HierarchyMode::ShiftedPlan, bool planner = true) {
  static std::map<std::string, RunSummary> cache;
  const std::string key =
      robot + to_string(kind) + "-" + to_string(mode) + (planner ? "" : "-no-planner");
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const RobotModel model = load_robot("robots/" + robot + ".yaml");
  const TaskSpec task = load_task("tasks/spiral.yaml");
  RunOptions opt;
  opt.controller = kind;
  opt.settings.hierarchy.mode = mode;
  if (!planner) opt.settings.planner.horizon = 0.0;
  return cache[key] = run_closed_loop(model, task, opt).summary;
}

/// `task`'s reference started at the end effector's pose at q (at rest).
TaskReference reference_at(const RobotModel& model, const TaskSpec& task, const Vector& q) {
  KinematicsData kin(model);
  compute_kinematics(model, kin, q, Vector::Zero(model.nv()));
  return TaskReference(task, kin.p, kin.R);
}
}  // namespace

class SpiralLoop : public ::testing::TestWithParam<std::tuple<std::string, ControllerKind>> {};

TEST_P(SpiralLoop, SpiralCompletesWithinEveryJointLimit) {
  const auto& [robot, kind] = GetParam();
  const RunSummary& s = cached_run(robot, kind);
  EXPECT_TRUE(s.ran_to_end);
  EXPECT_EQ(s.violations.position, 0);
  EXPECT_EQ(s.violations.velocity, 0);
  EXPECT_EQ(s.violations.acceleration, 0);
  EXPECT_LE(s.peak_qddot, 0.5 + 1e-9);
  if (kind == ControllerKind::Hmpc) {
    EXPECT_TRUE(s.completed) << robot << ": max position error " << s.position_error[3].max;
    EXPECT_EQ(s.fallbacks, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(AllRobotsAllControllers, SpiralLoop,
                         ::testing::Combine(::testing::ValuesIn(kRobots),
                                            ::testing::Values(ControllerKind::Hmpc,
                                                              ControllerKind::Mpc,
                                                              ControllerKind::Hqp)),
                         [](const auto& param_info) {
                           return std::get<0>(param_info.param) + "_" +
                                  to_string(std::get<1>(param_info.param));
                         });

class Hierarchy : public ::testing::TestWithParam<std::string> {};

TEST_P(Hierarchy, HmpcIsNoWorseOnTheHighPriorityThanItsHighLevelAlone) {
  const RunSummary& full = cached_run(GetParam(), ControllerKind::Hmpc);
  const RunSummary& high =
      cached_run(GetParam(), ControllerKind::Hmpc, HierarchyMode::HighLevelOnly);
  // The low level only moves inside the high level's achieved errors; allow
  // 10 % + 1 um for the closed loop's different path.
  for (int i = 0; i < 4; ++i)
    EXPECT_LE(full.position_error[i].median, 1.1 * high.position_error[i].median + 1e-6)
        << "axis " << i;
  // The secondary task: the high level alone also pulls toward the
  // planner's plan, which holds the orientation where the position allows,
  // so with the planner the low level tracks it no worse than the high level
  // alone (to 5 % + 1e-4 rad)...
  EXPECT_LE(full.orientation_error[3].median, 1.05 * high.orientation_error[3].median + 1e-4);
  // ... and without the planner it is the low level alone that tracks it:
  // better than the high level alone on every arm.
  const RunSummary& full_off =
      cached_run(GetParam(), ControllerKind::Hmpc, HierarchyMode::ShiftedPlan, false);
  const RunSummary& high_off =
      cached_run(GetParam(), ControllerKind::Hmpc, HierarchyMode::HighLevelOnly, false);
  EXPECT_LT(full_off.orientation_error[3].median, high_off.orientation_error[3].median);
}

// The paper's claim (section IV-A) is about its morphologies A-E; on the UR5
// and the Panda every controller is at the micrometre level.
class PaperClaim : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(MorphologiesAtoE, PaperClaim, ::testing::Values("A", "B", "C", "D", "E"));

TEST_P(PaperClaim, HmpcHasTheLowestMedianHighPriorityErrorOnEveryAxis) {
  const RunSummary& h = cached_run(GetParam(), ControllerKind::Hmpc);
  const RunSummary& m = cached_run(GetParam(), ControllerKind::Mpc);
  const RunSummary& q = cached_run(GetParam(), ControllerKind::Hqp);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(h.position_error[i].median, m.position_error[i].median) << "axis " << i;
    EXPECT_LT(h.position_error[i].median, q.position_error[i].median) << "axis " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(AllRobots, Hierarchy, ::testing::ValuesIn(kRobots));

// The shifted plan (default) against the fixed-model high level solved every
// step for the linearisation trajectory (HierarchyMode::Refined): the same
// tracking on every robot (docs/formulation.md
// section 5); allowed here: 20 % + 0.5 um on the medians, 20 % + 2 um on the
// maxima, the same orientation median to 5 %, no fallback.
TEST_P(Hierarchy, PlanFromThePreviousPeriodTracksAsAlgorithm1) {
  const RunSummary& plan = cached_run(GetParam(), ControllerKind::Hmpc);
  const RunSummary& paper = cached_run(GetParam(), ControllerKind::Hmpc, HierarchyMode::Refined);
  EXPECT_TRUE(plan.completed);
  EXPECT_EQ(plan.fallbacks, 0);
  for (int i = 0; i < 4; ++i) {
    EXPECT_LE(plan.position_error[i].median, 1.2 * paper.position_error[i].median + 5e-7)
        << "axis " << i;
    EXPECT_LE(plan.position_error[i].max, 1.2 * paper.position_error[i].max + 2e-6) << "axis " << i;
  }
  EXPECT_NEAR(plan.orientation_error[3].median, paper.orientation_error[3].median,
              0.05 * paper.orientation_error[3].median + 1e-6);
}

namespace {
/// Counts the solves of each solver a controller creates (in creation order:
/// high level, low level, refinement), delegating to the default backend.
struct SolveCounts {
  std::vector<int> solves;
};
class CountingSolver final : public QpSolver {
 public:
  CountingSolver(std::shared_ptr<SolveCounts> c, int index)
      : counts_(std::move(c)), index_(index), inner_(make_qp_solver(kDefaultQpBackend)) {}
  void setup(int n, int m, const QpSettings& s) override {
    inner_->setup(n, m, s);
    n_ = n;
    m_ = m;
  }
  QpStatus solve(const QpProblem& p, QpResult& r) noexcept override {
    ++counts_->solves[index_];
    return inner_->solve(p, r);
  }
  void reset() noexcept override { inner_->reset(); }
  QpBackend backend() const override { return inner_->backend(); }

 private:
  std::shared_ptr<SolveCounts> counts_;
  int index_;
  std::unique_ptr<QpSolver> inner_;
};
}  // namespace

// With the shifted plan the fixed-model high level runs once (the first
// step has no plan) and the refinement and the low level every step; with
// it off all three run every step. Both controllers on the same states.
TEST(Hierarchy, PlanFromPreviousSolvesTheHighLevelOnlyWithoutAPlan) {
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskSpec task = load_task("tasks/spiral.yaml");
  for (const bool from_plan : {true, false}) {
    SCOPED_TRACE(from_plan ? "shifted_plan" : "refined");
    auto counts = std::make_shared<SolveCounts>();
    counts->solves.assign(3, 0);
    auto created = std::make_shared<int>(0);
    const QpSolverFactory factory = [counts, created] {
      return std::make_unique<CountingSolver>(counts, (*created)++);
    };
    ControllerSettings s;
    s.hierarchy.mode = from_plan ? HierarchyMode::ShiftedPlan : HierarchyMode::Refined;
    auto ctrl = make_controller(ControllerKind::Hmpc, model, s, factory);
    ASSERT_EQ(*created, 3);
    KinematicsData kin(model);
    compute_pose(model, kin, model.home());
    const TaskReference reference(task, kin.p, kin.R);
    Vector q = model.home(), v = Vector::Zero(model.nv());
    ControlOutput out;
    out.qddot = Vector::Zero(model.nv());
    const int steps = 200;
    for (int k = 0; k < steps; ++k) {
      ASSERT_EQ(ctrl->step(k * s.dt, q, v, reference, out), ControlStatus::Ok)
          << "step " << k << ": " << to_string(out.reason) << ", high "
          << to_string(out.high_status) << ", low " << to_string(out.low_status);
      q += v * s.dt + 0.5 * out.qddot * s.dt * s.dt;
      v += out.qddot * s.dt;
    }
    EXPECT_EQ(counts->solves[0], from_plan ? 1 : steps) << "high level";
    EXPECT_EQ(counts->solves[1], steps) << "low level";
    EXPECT_EQ(counts->solves[2], steps) << "refinement";
  }
}

TEST(Safety, ArmLaunchedAtALimitStopsInsideItAndNeverLeavesTheViableSet) {
  // Joint 0 starts 1.2 rad from its upper limit at full speed toward it: the
  // horizon (0.1 s) cannot see the 4 s stop, the viability box must.
  const RobotModel model = load_robot("robots/D.yaml");
  const int nv = model.nv();
  const TaskSpec task = load_task("tasks/spiral.yaml");
  auto ctrl = make_controller(ControllerKind::Hmpc, model, ControllerSettings{});
  const TaskReference ref = reference_at(model, task, model.home());
  Vector q = model.home(), v = Vector::Zero(nv);
  q[0] = 2.75 - 4.0 - 1e-3;  // just viable at 2 rad/s
  v[0] = 2.0 - 1e-9;
  ASSERT_TRUE(is_viable(model.limits(), q, v));
  Simulator sim(q, v, 0.01);
  ControlOutput out;
  out.qddot = Vector::Zero(nv);
  for (int k = 0; k < 1500; ++k) {
    ctrl->step(k * 0.01, sim.q(), sim.v(), ref, out);
    ASSERT_NE(out.status, ControlStatus::RejectedState);
    for (int j = 0; j < nv; ++j) ASSERT_LE(std::abs(out.qddot[j]), 0.5 + 1e-12);
    sim.step(out.qddot);
    ASSERT_TRUE(is_viable(model.limits(), sim.q(), sim.v(), 1e-7))
        << "step " << k << " q0=" << sim.q()[0] << " v0=" << sim.v()[0];
  }
}

TEST(Safety, NonFiniteStateIsRejectedWithAZeroCommand) {
  const RobotModel model = load_robot("robots/B.yaml");
  const TaskSpec task = load_task("tasks/spiral.yaml");
  auto ctrl = make_controller(ControllerKind::Hmpc, model, ControllerSettings{});
  const TaskReference ref(task, Vector3::Zero(), Matrix3::Identity());
  Vector q = model.home(), v = Vector::Zero(model.nv());
  q[1] = std::numeric_limits<double>::quiet_NaN();
  ControlOutput out;
  out.qddot = Vector::Ones(model.nv());
  EXPECT_EQ(ctrl->step(0.0, q, v, ref, out), ControlStatus::RejectedState);
  EXPECT_TRUE(out.qddot.isZero());
}

TEST(Safety, OutOfLimitStateBrakesAndSaysSo) {
  const RobotModel model = load_robot("robots/B.yaml");
  const TaskSpec task = load_task("tasks/spiral.yaml");
  auto ctrl = make_controller(ControllerKind::Mpc, model, ControllerSettings{});
  const TaskReference ref(task, Vector3::Zero(), Matrix3::Identity());
  Vector q = model.home(), v = Vector::Zero(model.nv());
  q[2] = 2.7;
  v[2] = 1.5;  // cannot stop before 2.75
  ControlOutput out;
  out.qddot = Vector::Zero(model.nv());
  EXPECT_EQ(ctrl->step(0.0, q, v, ref, out), ControlStatus::Fallback);
  EXPECT_EQ(out.reason, FallbackReason::StateOutOfLimits);
  EXPECT_NEAR(out.qddot[2], -0.5, 1e-12);
}

// A known one-period delay, compensated: on the kinematic plant the
// prediction over the delay is exact, so the delayed loop tracks as the
// undelayed one does; told nothing, the same controller tracks worse.
TEST(DelayCompensation, AKnownDelayOnTheKinematicPlantCostsNoTracking) {
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskSpec task = load_task("tasks/spiral.yaml");
  for (const ControllerKind kind : {ControllerKind::Hmpc, ControllerKind::Mpc}) {
    RunOptions opt;
    opt.controller = kind;
    const RunSummary base = run_closed_loop(model, task, opt).summary;
    opt.disturbances.command_delay = true;
    const RunSummary told = run_closed_loop(model, task, opt).summary;
    opt.inform_controller = false;
    const RunSummary blind = run_closed_loop(model, task, opt).summary;
    SCOPED_TRACE(to_string(kind));
    EXPECT_TRUE(told.completed);
    EXPECT_EQ(told.violations.total(), 0);
    // No worse than without the delay, by more than 5 %. One-sided: the two
    // loops differ by rounding from the first delayed step on, and which of
    // them ends a few per cent better depends on the build (under ASan the
    // delayed hmpc loop's median was 8 % lower).
    EXPECT_LE(told.position_error[3].median, 1.05 * base.position_error[3].median + 1e-9);
    EXPECT_LE(told.position_error[3].max, 1.05 * base.position_error[3].max + 1e-9);
    // hmpc's plan assumes its command acts at once: blind to the delay it
    // tracks several times worse (mpc's error is its own lag, and the
    // delay changes it little).
    if (kind == ControllerKind::Hmpc) {
      EXPECT_GT(blind.position_error[3].median, 2.0 * told.position_error[3].median);
    }
  }
}

// The first input lies in the viable box of the tightened limits at the
// state the controller plans from: the measured position with the measured
// velocity, or with the commands' velocity (VelocitySource::Command: the
// first measured velocity plus dt times every command the arm applied,
// here one period late), predicted over the known delay. With Command it
// also lies in the measured state's box (predicted the same way), for which
// the margins are made, wherever the two boxes meet, and in the measured
// state's box where they do not.
TEST(DelayCompensation, TheFirstInputStaysInTheTightenedViableBoxOfThePredictedState) {
  const RobotModel model = load_robot("robots/A.yaml");
  for (const VelocitySource source : {VelocitySource::Command, VelocitySource::Measured}) {
    SCOPED_TRACE(to_string(source));
    ControllerSettings s;
    s.arm.command_delay = true;
    s.arm.velocity_source = source;
    s.arm.position_noise = 1e-4;
    s.arm.velocity_noise = 1e-3;
    const JointLimits L = controller_limits(model.limits(), s);
    const double dv = limit_margins(s).velocity;
    auto ctrl = make_controller(ControllerKind::Hmpc, model, s);
    const TaskSpec task = load_task("tasks/around_base_A.yaml");
    const TaskReference ref = reference_at(model, task, model.home());
    PlantOptions po;
    po.command_delay = true;
    po.position_noise = 1e-4;
    po.velocity_noise = 1e-3;
    KinematicPlant plant(model, s.dt, po);
    ControlOutput out;
    out.qddot = Vector::Zero(model.nv());
    const int nv = model.nv();
    Vector pending = Vector::Zero(nv), applied = Vector::Zero(nv), lb(nv), ub(nv);
    Vector mlb(nv), mub(nv);
    Vector v_cmd = plant.measured_v();
    int checked = 0;
    for (int k = 0; k < 2000; ++k) {
      const Vector q = plant.measured_q();
      if (k > 0) {
        v_cmd += s.dt * applied;
        v_cmd += (s.dt / kCommandVelocityTime) * (plant.measured_v() - v_cmd);
      }
      const Vector v = source == VelocitySource::Command ? v_cmd : plant.measured_v();
      ctrl->step(k * s.dt, q, plant.measured_v(), ref, out);
      const Vector qp = q + s.dt * v + 0.5 * s.dt * s.dt * pending;
      const Vector vp = v + s.dt * pending;
      viable_acceleration_bounds(L, s.dt, qp, vp, lb, ub, dv);
      const Vector qm = q + s.dt * plant.measured_v() + 0.5 * s.dt * s.dt * pending;
      const Vector vm = plant.measured_v() + s.dt * pending;
      viable_acceleration_bounds(L, s.dt, qm, vm, mlb, mub, dv);
      for (int j = 0; j < nv; ++j) {
        const bool meet = std::max(lb[j], mlb[j]) <= std::min(ub[j], mub[j]);
        if (meet || source == VelocitySource::Measured) {
          ASSERT_GE(out.qddot[j], lb[j] - 1e-12) << "step " << k << " joint " << j;
          ASSERT_LE(out.qddot[j], ub[j] + 1e-12) << "step " << k << " joint " << j;
        }
        ASSERT_GE(out.qddot[j], mlb[j] - 1e-12) << "step " << k << " joint " << j;
        ASSERT_LE(out.qddot[j], mub[j] + 1e-12) << "step " << k << " joint " << j;
      }
      ++checked;
      applied = pending;  // the delayed arm applies the last command over this period
      pending = out.qddot;
      plant.step(out.qddot);
    }
    EXPECT_EQ(checked, 2000);
  }
}

// With VelocitySource::Command, a measured velocity that runs a joint into
// its limit while the commands' velocity does not (a push, a servo that
// overshoots) still gets the measured state's braking: the command lies in
// the measured state's viable box, far narrower here than the box of the
// commands' velocity. Two cases: the measured state beyond viability (its
// box is the recovery point, -A) and just viable (its box an interval at
// least 0.1 rad/s^2 wide, below what the task asks); each with and without
// a delay (the boxes of the states predicted over it). The task starts at
// the arm's pose, so that it asks for no braking itself: with Command the
// command is the measured box's upper end, which the projection made it.
TEST(VelocitySource, TheCommandKeepsTheMeasuredStateViable) {
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskSpec task = load_task("tasks/spiral.yaml");
  const int nv = model.nv();
  for (const bool delay : {false, true})
    for (const bool viable : {false, true})
      for (const ControllerKind kind :
           {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp})
        for (const VelocitySource source : {VelocitySource::Command, VelocitySource::Measured}) {
          SCOPED_TRACE(std::string(delay ? "delay " : "") + (viable ? "viable " : "beyond ") +
                       to_string(kind) + " " + to_string(source));
          ControllerSettings s;
          s.arm.velocity_source = source;
          s.arm.command_delay = delay;
          const JointLimits L = controller_limits(model.limits(), s);
          const double dv = limit_margins(s).velocity, dt = s.dt;
          // Joint 0 measured at 0.9 v_max toward its upper limit after a step
          // at rest (the anchor), `room` inside the limit: 1 rad (it cannot
          // stop: 3.24 rad needed), or the least room, in 1 mrad steps, whose
          // box is 0.1 rad/s^2 wide (outside the limit margin's band, 0.55
          // rad, whose cost would brake it anyway).
          Vector v = Vector::Zero(nv), lb(nv), ub(nv), clb(nv), cub(nv);
          v[0] = 0.9 * L.v_max[0];
          Vector q = model.home();
          // The state the controller boxes: (q, v), or with the delay its
          // prediction one period on under the pending command.
          auto box_at = [&](const Vector& vs, const Vector& pending, Vector& lo, Vector& hi) {
            const Vector qs = delay ? Vector(q + dt * vs + 0.5 * dt * dt * pending) : q;
            const Vector vp = delay ? Vector(vs + dt * pending) : vs;
            viable_acceleration_bounds(L, dt, qs, vp, lo, hi, dv);
          };
          double room = 1.0;
          if (viable) {
            for (room = v[0] * v[0] / (2 * L.a_max[0]);; room += 1e-3) {
              q[0] = L.q_max[0] - room;
              box_at(v, Vector::Zero(nv), lb, ub);
              if (ub[0] - lb[0] >= 0.1) break;
            }
          }
          q[0] = L.q_max[0] - room;
          ASSERT_GT(room, 0.6);
          const TaskReference ref = reference_at(model, task, q);
          auto ctrl = make_controller(kind, model, s);
          ControlOutput out;
          out.qddot = Vector::Zero(nv);
          ctrl->step(0.0, q, Vector::Zero(nv), ref, out);
          const Vector pending = out.qddot;
          box_at(v, pending, lb, ub);
          if (source == VelocitySource::Command) {
            // The commands' velocity (and position, with the delay) near rest:
            // its box reaches far above the measured state's.
            const Vector a_arm = delay ? Vector::Zero(nv) : pending;
            Vector v_cmd = dt * a_arm;
            v_cmd += (dt / kCommandVelocityTime) * (v - v_cmd);
            box_at(v_cmd, pending, clb, cub);
            ASSERT_GT(cub[0], ub[0] + 0.1);
          }
          ctrl->step(dt, q, v, ref, out);
          if (viable) {
            EXPECT_EQ(out.status, ControlStatus::Ok);
            EXPECT_LT(lb[0], ub[0]);
          }
          EXPECT_GE(out.qddot[0], lb[0] - 1e-12);
          EXPECT_LE(out.qddot[0], ub[0] + 1e-12);
          // With Command the levels plan from near rest and ask for more.
          if (source == VelocitySource::Command) {
            EXPECT_NEAR(out.qddot[0], ub[0], 1e-12);
          }
        }
}

// The velocity a step starts from is the measured one with
// VelocitySource::Measured; with Command it is anchored on the measured one
// at the first step and after reset(), then advanced by dt times the command
// the arm applied over the last period (with command_delay, the one before
// it; after a rejected step, which returns zero, too) and moved toward the
// measurement by dt / kCommandVelocityTime of the gap. The test runs that
// recursion itself on measured velocities off by up to 0.5 rad/s, with and
// without a delay, one of them NaN (a rejected step), and compares the
// step's first predicted velocity (with a delay, the prediction one period
// on: v0 + dt a_pending). On the kinematic plant without noise, told the
// delay if any, the commands' velocity is the arm's own, so Command and
// Measured give hmpc's same log bit for bit.
TEST(VelocitySource, CommandIsTheCommandsIntegralPulledSlowlyTowardTheMeasurement) {
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskSpec task = load_task("tasks/spiral.yaml");
  const TaskReference ref = reference_at(model, task, model.home());
  const int nv = model.nv();
  constexpr int kReset = 200, kRejected = 120;
  for (const bool delay : {false, true})
    for (const ControllerKind kind :
         {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp})
      for (const VelocitySource source : {VelocitySource::Command, VelocitySource::Measured}) {
        SCOPED_TRACE(std::string(delay ? "delay " : "") + to_string(kind) + " " +
                     to_string(source));
        ControllerSettings s;
        s.arm.velocity_source = source;
        s.arm.command_delay = delay;
        auto ctrl = make_controller(kind, model, s);
        PlantOptions po;
        po.command_delay = delay;
        KinematicPlant plant(model, s.dt, po);
        ControlOutput out;
        out.qddot = Vector::Zero(nv);
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> junk(-0.5, 0.5);
        const double pull = s.dt / kCommandVelocityTime;
        // The arm applies `arm` over the period after each step; `pending`
        // is the controller's last command.
        Vector v_cmd(nv), arm = Vector::Zero(nv), pending = Vector::Zero(nv);
        int compared = 0;
        for (int k = 0; k < 300; ++k) {
          Vector v = plant.v();
          for (int j = 0; j < nv; ++j) v[j] += junk(rng);
          if (k == kRejected) v[0] = std::numeric_limits<double>::quiet_NaN();
          if (k == kReset) ctrl->reset();
          if (k == 0 || k == kReset) {
            v_cmd = v;
          } else {
            v_cmd += s.dt * arm;
            if (k != kRejected) v_cmd += pull * (v - v_cmd);
          }
          ctrl->step(k * s.dt, plant.q(), v, ref, out);
          if (k == kRejected) {
            ASSERT_EQ(out.status, ControlStatus::RejectedState);
            arm = delay ? pending : Vector::Zero(nv);
            pending.setZero();
          } else {
            // With Command, a measured velocity this far off can make the
            // measured state non-viable: reported, the command computed all
            // the same.
            ASSERT_TRUE(out.status == ControlStatus::Ok ||
                        (source == VelocitySource::Command &&
                         out.status == ControlStatus::Fallback &&
                         out.reason == FallbackReason::StateOutOfLimits))
                << "step " << k;
            const Vector& v0 = source == VelocitySource::Command ? v_cmd : v;
            const Vector expected = delay ? Vector(v0 + s.dt * pending) : v0;
            ASSERT_LE((ctrl->prediction().qdot.col(0) - expected).cwiseAbs().maxCoeff(), 1e-12)
                << "step " << k;
            ++compared;
            arm = delay ? pending : out.qddot;
            pending = out.qddot;
          }
          plant.step(out.qddot);
        }
        EXPECT_EQ(compared, 299);
      }
  for (const bool delay : {false, true}) {
    SCOPED_TRACE(delay ? "delay" : "no delay");
    RunOptions opt;
    opt.disturbances.command_delay = delay;
    opt.settings.arm.velocity_source = VelocitySource::Command;
    const RunResult command = run_closed_loop(model, task, opt);
    opt.settings.arm.velocity_source = VelocitySource::Measured;
    const RunResult measured = run_closed_loop(model, task, opt);
    ASSERT_EQ(command.log.steps, measured.log.steps);
    ASSERT_EQ(command.log.columns, measured.log.columns);
    for (std::size_t c = 0; c < command.log.columns.size(); ++c) {
      if (command.log.columns[c] == "solve_us") continue;  // wall time
      ASSERT_EQ(command.log.data.col(c), measured.log.data.col(c)) << command.log.columns[c];
    }
  }
}

// reset() forgets everything a run left behind: after it, a controller given
// the same measurements as a new one returns the same commands bit for bit
// (every controller, the planner on and off; without a delay, whose pending
// command reset() keeps as a fact of the arm).
TEST(Reset, AControllerAfterResetIsANewController) {
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskSpec task = load_task("tasks/spiral.yaml");
  const TaskReference ref = reference_at(model, task, model.home());
  const int nv = model.nv();
  for (const bool planner : {true, false})
    for (const ControllerKind kind :
         {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp})
      for (const PlannerMode mode : {PlannerMode::InStep, PlannerMode::Sliced})
        for (const VelocitySource source : {VelocitySource::Command, VelocitySource::Measured}) {
          if (!planner && mode == PlannerMode::Sliced) continue;
          SCOPED_TRACE(std::string(planner ? "planner " : "no planner ") + to_string(kind) + " " +
                       to_string(mode) + " " + to_string(source));
          ControllerSettings s;
          if (!planner) s.planner.horizon = 0.0;
          s.planner.mode = mode;
          s.arm.velocity_source = source;
          auto used = make_controller(kind, model, s);
          KinematicPlant plant(model, s.dt, PlantOptions{});
          ControlOutput out;
          out.qddot = Vector::Zero(nv);
          for (int k = 0; k < 137; ++k) {  // not a multiple of the planner's period
            ASSERT_EQ(used->step(k * s.dt, plant.q(), plant.v(), ref, out), ControlStatus::Ok);
            plant.step(out.qddot);
          }
          used->reset();
          auto fresh = make_controller(kind, model, s);
          ControlOutput out_fresh;
          out_fresh.qddot = Vector::Zero(nv);
          for (int k = 0; k < 150; ++k) {
            fresh->step(k * s.dt, plant.q(), plant.v(), ref, out_fresh);
            used->step(k * s.dt, plant.q(), plant.v(), ref, out);
            ASSERT_EQ(out.status, out_fresh.status) << "step " << k;
            ASSERT_EQ(out.qddot, out_fresh.qddot)
                << "step " << k << ": " << (out.qddot - out_fresh.qddot).cwiseAbs().maxCoeff();
            plant.step(out_fresh.qddot);
          }
        }
}
