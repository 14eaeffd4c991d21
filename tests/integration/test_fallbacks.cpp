// Fallback injection: a QP solver that fails on chosen calls (iteration cap,
// infeasible, numerical error, NaN answer) under every controller. The
// command must stay inside the viable bounds and the joint limits, the
// status must say Fallback with the cause, and a closed loop with faults at
// random (seeded) steps never violates a limit and recovers. Also targets out
// of reach and a path through the fully stretched (singular) arm.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "hmpc/control/controller.hpp"
#include "hmpc/control/safety.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/sim/simulator.hpp"

using namespace hmpc;

namespace {

enum class Fault { None, MaxIterations, Infeasible, NumericalError, NanSolution };

const char* name_of(Fault f) {
  switch (f) {
    case Fault::None:
      return "none";
    case Fault::MaxIterations:
      return "max_iterations";
    case Fault::Infeasible:
      return "infeasible";
    case Fault::NumericalError:
      return "numerical_error";
    case Fault::NanSolution:
      return "nan_solution";
  }
  return "?";
}

FallbackReason expected_reason(Fault f) {
  switch (f) {
    case Fault::MaxIterations:
      return FallbackReason::QpMaxIterations;
    case Fault::Infeasible:
      return FallbackReason::QpInfeasible;
    case Fault::NumericalError:
      return FallbackReason::QpNumericalError;
    case Fault::NanSolution:
      return FallbackReason::NonFiniteCommand;
    case Fault::None:
      break;
  }
  return FallbackReason::None;
}

/// What the test wants the solvers to do on the next solve(); shared by
/// every solver of one controller. Solvers are numbered in creation order
/// (the controllers make high, low, then hmpc's refinement level).
struct FaultPlan {
  Fault fault = Fault::None;
  unsigned solver_mask = ~0u;  ///< which solvers the fault hits
  int solvers = 0;             ///< created so far
  int injected = 0;            ///< faults actually returned
};

/// Delegates to qpOASES, but fails when the plan says so.
class FaultySolver final : public QpSolver {
 public:
  FaultySolver(std::shared_ptr<FaultPlan> plan, int index)
      : plan_(std::move(plan)), index_(index), inner_(make_qp_solver(QpBackend::QpOases)) {}
  void setup(int n, int m, const QpSettings& s) override {
    inner_->setup(n, m, s);
    n_ = n;
    m_ = m;
    cap_ = s.max_iterations;
  }
  QpStatus solve(const QpProblem& p, QpResult& r) noexcept override {
    const bool hit = plan_->fault != Fault::None && ((plan_->solver_mask >> index_) & 1u);
    if (!hit) return inner_->solve(p, r);
    ++plan_->injected;
    switch (plan_->fault) {
      case Fault::MaxIterations:
        // The real solver's iterate, reported as stopped at the cap.
        inner_->solve(p, r);
        r.iterations = cap_;
        return r.status = QpStatus::MaxIterations;
      case Fault::Infeasible:
        return r.status = QpStatus::Infeasible;
      case Fault::NumericalError:
        return r.status = QpStatus::NumericalError;
      case Fault::NanSolution:
        // A "solved" answer with a NaN in the first input.
        inner_->solve(p, r);
        r.x[0] = std::numeric_limits<double>::quiet_NaN();
        return r.status = QpStatus::Solved;
      case Fault::None:
        break;
    }
    return inner_->solve(p, r);
  }
  void reset() noexcept override { inner_->reset(); }
  QpBackend backend() const override { return QpBackend::QpOases; }

 private:
  std::shared_ptr<FaultPlan> plan_;
  int index_;
  std::unique_ptr<QpSolver> inner_;
  int cap_ = 0;
};

QpSolverFactory faulty_factory(const std::shared_ptr<FaultPlan>& plan) {
  return [plan] { return std::make_unique<FaultySolver>(plan, plan->solvers++); };
}

const ControllerKind kKinds[] = {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp};
const Fault kFaults[] = {Fault::MaxIterations, Fault::Infeasible, Fault::NumericalError,
                         Fault::NanSolution};

/// The command is inside the viable bounds of (q, v), |qddot| <= a_max, and
/// the successor after one period lies inside the position and velocity limits.
::testing::AssertionResult command_is_safe(const JointLimits& L, double dt, const Vector& q,
                                           const Vector& v, const Vector& a) {
  const int n = static_cast<int>(q.size());
  Vector lb(n), ub(n);
  viable_acceleration_bounds(L, dt, q, v, lb, ub);
  if (!a.allFinite()) return ::testing::AssertionFailure() << "non-finite command";
  for (int j = 0; j < n; ++j) {
    const double qn = q[j] + v[j] * dt + 0.5 * a[j] * dt * dt, vn = v[j] + a[j] * dt;
    if (a[j] < lb[j] - 1e-9 || a[j] > ub[j] + 1e-9)
      return ::testing::AssertionFailure() << "joint " << j << ": qddot " << a[j]
                                           << " outside viable [" << lb[j] << ", " << ub[j] << "]";
    if (std::abs(a[j]) > L.a_max[j] + 1e-9)
      return ::testing::AssertionFailure() << "joint " << j << ": |qddot| " << a[j];
    if (qn > L.q_max[j] + 1e-9 || qn < L.q_min[j] - 1e-9 || std::abs(vn) > L.v_max[j] + 1e-9)
      return ::testing::AssertionFailure()
             << "joint " << j << ": successor (" << qn << ", " << vn << ") outside the limits";
  }
  return ::testing::AssertionSuccess();
}

TaskSpec spiral_task() { return load_task("tasks/spiral.yaml"); }

TaskSpec line_task(const std::vector<Vector3>& points, double v_max, double a_max) {
  std::vector<Waypoint> w;
  for (const auto& p : points) {
    Waypoint x;
    x.p = p;
    w.push_back(x);
  }
  TaskSpec t;
  t.name = "line";
  t.frame = TaskFrame::Start;
  t.path = make_waypoint_trajectory(w, v_max, a_max);
  TaskPhase ph;
  ph.t_end = t.path->duration();
  ph.t_motion_end = ph.t_end;
  t.phases = {ph};
  return t;
}

}  // namespace

// Drive the arm into motion with healthy solves, then inject each cause on
// one step, on every solver (so whichever level runs first fails).
TEST(FallbackInjection, EveryCauseUnderEveryControllerBrakesInsideTheLimitsAndSaysWhy) {
  const RobotModel model = load_robot("robots/B.yaml");
  const ControllerSettings settings;
  const double dt = settings.dt;
  for (ControllerKind kind : kKinds)
    for (Fault fault : kFaults) {
      SCOPED_TRACE(std::string(to_string(kind)) + " / " + name_of(fault));
      auto plan = std::make_shared<FaultPlan>();
      auto ctl = make_controller(kind, model, settings, faulty_factory(plan));
      ASSERT_GE(plan->solvers, kind == ControllerKind::Mpc ? 1 : 2);
      KinematicsData kin(model);
      compute_kinematics(model, kin, model.home(), Vector::Zero(model.nv()));
      const TaskReference ref(spiral_task(), kin.p, kin.R);
      Simulator sim(model.home(), Vector::Zero(model.nv()), dt);
      ControlOutput out;
      out.qddot = Vector::Zero(model.nv());
      for (int k = 0; k < 400; ++k) {  // up to speed (the spiral accelerates)
        ASSERT_EQ(ctl->step(k * dt, sim.q(), sim.v(), ref, out), ControlStatus::Ok) << k;
        sim.step(out.qddot);
      }
      ASSERT_GT(sim.v().norm(), 1e-3) << "the arm should be moving when the fault hits";
      plan->fault = fault;
      const int before = plan->injected;
      const ControlStatus st = ctl->step(400 * dt, sim.q(), sim.v(), ref, out);
      EXPECT_GT(plan->injected, before);
      EXPECT_EQ(st, ControlStatus::Fallback);
      EXPECT_EQ(out.status, ControlStatus::Fallback);
      EXPECT_EQ(out.reason, expected_reason(fault)) << to_string(out.reason);
      EXPECT_TRUE(command_is_safe(model.limits(), dt, sim.q(), sim.v(), out.qddot));
      // The fallback decelerates: no joint speeds up.
      for (int j = 0; j < model.nv(); ++j)
        EXPECT_LE(std::abs(sim.v()[j] + out.qddot[j] * dt), std::abs(sim.v()[j]) + 1e-12) << j;
      // Healthy again on the next step.
      plan->fault = Fault::None;
      sim.step(out.qddot);
      EXPECT_EQ(ctl->step(401 * dt, sim.q(), sim.v(), ref, out), ControlStatus::Ok);
      EXPECT_TRUE(command_is_safe(model.limits(), dt, sim.q(), sim.v(), out.qddot));
    }
}

// A failure of the low level alone (hmpc, hqp): the high level's answer is
// still a valid command, so the primary task is kept; the status says which
// cause hit the low level.
TEST(FallbackInjection, LowLevelFailureKeepsTheHighLevelsCommand) {
  const RobotModel model = load_robot("robots/B.yaml");
  const ControllerSettings settings;
  const double dt = settings.dt;
  for (ControllerKind kind : {ControllerKind::Hmpc, ControllerKind::Hqp})
    for (Fault fault : kFaults) {
      SCOPED_TRACE(std::string(to_string(kind)) + " / " + name_of(fault));
      auto plan = std::make_shared<FaultPlan>();
      auto ctl = make_controller(kind, model, settings, faulty_factory(plan));
      KinematicsData kin(model);
      compute_kinematics(model, kin, model.home(), Vector::Zero(model.nv()));
      const TaskReference ref(spiral_task(), kin.p, kin.R);
      Simulator sim(model.home(), Vector::Zero(model.nv()), dt);
      ControlOutput out;
      out.qddot = Vector::Zero(model.nv());
      for (int k = 0; k < 300; ++k) {
        ctl->step(k * dt, sim.q(), sim.v(), ref, out);
        sim.step(out.qddot);
      }
      plan->fault = fault;
      plan->solver_mask = 1u << 1;  // the low level only
      ctl->step(300 * dt, sim.q(), sim.v(), ref, out);
      EXPECT_EQ(out.status, ControlStatus::Fallback);
      EXPECT_EQ(out.high_status, QpStatus::Solved);
      if (fault == Fault::NanSolution)
        EXPECT_EQ(out.reason, FallbackReason::NonFiniteCommand) << to_string(out.reason);
      else
        EXPECT_EQ(out.reason, expected_reason(fault)) << to_string(out.reason);
      EXPECT_TRUE(command_is_safe(model.limits(), dt, sim.q(), sim.v(), out.qddot));
    }
}

// Faults at random steps (seeded), random causes, random levels: every
// command is safe, every fault is reported, and once the faults stop the
// arm catches the task up again.
TEST(FallbackInjection, ClosedLoopWithRandomFaultsNeverViolatesALimitAndRecovers) {
  const RobotModel model = load_robot("robots/B.yaml");
  const ControllerSettings settings;
  const double dt = settings.dt;
  const TaskSpec task = spiral_task();
  const JointLimits& L = model.limits();
  for (ControllerKind kind : kKinds) {
    SCOPED_TRACE(to_string(kind));
    std::mt19937 rng(20261213u + static_cast<unsigned>(kind));
    std::bernoulli_distribution hit(0.03);
    std::uniform_int_distribution<int> cause(0, 3), level(0, 2);
    auto plan = std::make_shared<FaultPlan>();
    auto ctl = make_controller(kind, model, settings, faulty_factory(plan));
    KinematicsData kin(model);
    compute_kinematics(model, kin, model.home(), Vector::Zero(model.nv()));
    const TaskReference ref(task, kin.p, kin.R);
    Simulator sim(model.home(), Vector::Zero(model.nv()), dt);
    ControlOutput out;
    out.qddot = Vector::Zero(model.nv());
    TaskSample s;
    const int steps = static_cast<int>(std::ceil(task.duration() / dt)) + 1;
    const int faults_until = steps / 2;  // faults during the first half, while moving fast
    int faults = 0, reported = 0;
    double worst_late_error = 0;
    for (int k = 0; k < steps; ++k) {
      const bool inject = k > 100 && k < faults_until && hit(rng);
      const Fault f = inject ? kFaults[cause(rng)] : Fault::None;
      plan->fault = f;
      plan->solver_mask = kind == ControllerKind::Mpc ? 1u : (level(rng) == 0 ? 1u << 1 : ~0u);
      const int before = plan->injected;
      const ControlStatus st = ctl->step(k * dt, sim.q(), sim.v(), ref, out);
      ASSERT_NE(st, ControlStatus::RejectedState) << k;
      if (plan->injected > before) {
        ++faults;
        EXPECT_EQ(st, ControlStatus::Fallback) << "step " << k << " " << name_of(f);
      }
      reported += st == ControlStatus::Fallback;
      ASSERT_TRUE(command_is_safe(L, dt, sim.q(), sim.v(), out.qddot)) << "step " << k;
      sim.step(out.qddot);
      for (int j = 0; j < model.nv(); ++j) {
        ASSERT_LE(sim.q()[j], L.q_max[j] + 1e-9);
        ASSERT_GE(sim.q()[j], L.q_min[j] - 1e-9);
        ASSERT_LE(std::abs(sim.v()[j]), L.v_max[j] + 1e-9);
      }
      if (k > faults_until + 500) {  // 5 s after the last fault
        EXPECT_NE(st, ControlStatus::Fallback) << "step " << k;
        compute_pose(model, kin, sim.q());
        ref.sample((k + 1) * dt, s);
        worst_late_error = std::max(worst_late_error, (kin.p - s.p).norm());
      }
    }
    EXPECT_GT(faults, 10) << "the seed should inject a fair number of faults";
    EXPECT_GE(reported, faults);
    // Recovered: back on the spiral within the completion tolerance.
    EXPECT_LT(worst_late_error, 0.01);
  }
}

namespace {
struct HardRun {
  RunSummary summary;
  RunDiagnosis jerk;          ///< rms_jerk, jumps_free, jumps_forced
  double progress = 0;        ///< out of reach: how far the ee moved toward the target, m
  double final_error = 0;     ///< singular path: distance from the start at the end, m
  double sigma_min_seen = 0;  ///< singular path: smallest position-rows sigma on the way
};

Vector last_q(const RunResult& r) {
  Vector q(r.summary.dof);
  for (int j = 0; j < r.summary.dof; ++j) q[j] = r.log.data(r.log.steps - 1, 2 + j);
  return q;
}

/// A target 3 m away along the horizontal direction of the home ee position.
HardRun out_of_reach(const std::string& robot, ControllerKind kind,
                     const ControllerSettings& settings = {}) {
  const RobotModel model = load_robot("robots/" + robot + ".yaml");
  KinematicsData kin(model);
  compute_pose(model, kin, model.home());
  const Vector3 p0 = kin.p;
  const Vector3 out_dir = Vector3(p0.x(), p0.y(), 0).normalized();
  RunOptions opt;
  opt.settings = settings;
  opt.controller = kind;
  opt.settle_time = 5.0;
  const RunResult r =
      run_closed_loop(model, line_task({Vector3::Zero(), 3.0 * out_dir}, 0.3, 0.3), opt);
  HardRun h{r.summary, diagnose_run(model, r)};
  compute_pose(model, kin, last_q(r));
  h.progress = (kin.p - p0).dot(out_dir);
  std::printf(
      "out of reach %s %s: moved %.3f m out, peak qdot %.3f, peak jerk %.2f, rms jerk "
      "%.3f, acceleration jumps > a_max %d (+ %d forced by the viability box), fallbacks %d\n",
      robot.c_str(), to_string(kind), h.progress, h.summary.peak_qdot, h.summary.peak_jerk,
      h.jerk.rms_jerk, h.jerk.jumps_free, h.jerk.jumps_forced, h.summary.fallbacks);
  return h;
}

/// Out along the line from the base through the ee, `overshoot` m past full
/// extension (singular there), and back to the start, then 10 s at rest.
HardRun through_singularity(ControllerKind kind, double overshoot = 0.1,
                            const ControllerSettings& settings = {}) {
  const RobotModel model = load_robot("robots/B.yaml");
  KinematicsData kin(model);
  compute_pose(model, kin, model.home());
  const Vector3 p0 = kin.p;
  const Vector3 dir = p0.normalized();
  const double d = model.reach() - p0.norm() + overshoot;
  RunOptions opt;
  opt.settings = settings;
  opt.controller = kind;
  opt.settle_time = 10.0;
  const RunResult r =
      run_closed_loop(model, line_task({Vector3::Zero(), d * dir, Vector3::Zero()}, 0.2, 0.2), opt);
  HardRun h{r.summary, diagnose_run(model, r)};
  h.sigma_min_seen = h.jerk.sigma_min;
  compute_pose(model, kin, last_q(r));
  h.final_error = (kin.p - p0).norm();
  std::printf(
      "singular path %s: out %.3f m, sigma_min seen %.4f, final error %.4f m, peak jerk "
      "%.2f, rms jerk %.3f, acceleration jumps > a_max %d (+ %d forced by the viability box), "
      "fallbacks %d\n",
      to_string(kind), d, h.sigma_min_seen, h.final_error, h.summary.peak_jerk, h.jerk.rms_jerk,
      h.jerk.jumps_free, h.jerk.jumps_forced, h.summary.fallbacks);
  return h;
}
}  // namespace

// A target 3 m away (the arms reach 1.0-1.7 m): the arm goes as far as it
// can, stays inside every limit, and the summary says "not completed".
TEST(HardTasks, TargetOutOfReachStaysInsideTheLimitsAndIsNotCompleted) {
  for (const char* robot : {"B", "D"})
    for (ControllerKind kind : kKinds) {
      SCOPED_TRACE(std::string(robot) + " " + to_string(kind));
      const HardRun h = out_of_reach(robot, kind);
      EXPECT_TRUE(h.summary.ran_to_end);
      EXPECT_FALSE(h.summary.completed);
      EXPECT_EQ(h.summary.violations.total(), 0);
      EXPECT_LE(h.summary.peak_qdot, h.summary.limits.v_max.maxCoeff() + 1e-9);
      EXPECT_LE(h.summary.peak_qddot, h.summary.limits.a_max.maxCoeff() + 1e-9);
      EXPECT_GT(h.progress, 0.2) << "it should go as far as it can";
    }
}

// Through the stretched-out (singular) arm and back: no violation, not
// completed, close to singular on the way (B's home: 0.40).
TEST(HardTasks, PathThroughTheStretchedOutArmStaysInsideTheLimits) {
  for (ControllerKind kind : kKinds) {
    SCOPED_TRACE(to_string(kind));
    const HardRun h = through_singularity(kind);
    EXPECT_TRUE(h.summary.ran_to_end);
    EXPECT_FALSE(h.summary.completed);
    EXPECT_EQ(h.summary.violations.total(), 0);
    EXPECT_LE(h.summary.peak_qdot, h.summary.limits.v_max.maxCoeff() + 1e-9);
    EXPECT_LT(h.sigma_min_seen, 0.1);
  }
}

namespace {
/// Smoothness on the two hard tasks under `settings`, for every controller:
/// out of reach, rms jerk < 5 rad/s^3, < 20 free jumps > a_max, no fallback,
/// no violation and some progress; on the singular path at seven overshoots
/// past full extension, rms jerk < 5 rad/s^3 (hqp: < `hqp_singular_jerk`),
/// < 20 free jumps, no violation and no fallback.
void expect_smooth_on_hard_tasks(const ControllerSettings& settings, double hqp_singular_jerk) {
  for (ControllerKind kind : kKinds) {
    SCOPED_TRACE(to_string(kind));
    for (const char* robot : {"B", "D"}) {
      const HardRun h = out_of_reach(robot, kind, settings);
      EXPECT_LT(h.jerk.rms_jerk, 5.0) << robot << " rad/s^3";
      EXPECT_LT(h.jerk.jumps_free, 20) << robot;
      EXPECT_EQ(h.summary.fallbacks, 0) << robot;
      EXPECT_EQ(h.summary.violations.total(), 0) << robot;
      EXPECT_GT(h.progress, 0.2) << robot << ": it should go as far as it can";
    }
    const double overshoots[] = {0.05, 0.07, 0.09, 0.1, 0.11, 0.13, 0.15};
    for (const double d : overshoots) {
      const HardRun h = through_singularity(kind, d, settings);
      EXPECT_LT(h.jerk.rms_jerk, kind == ControllerKind::Hqp ? hqp_singular_jerk : 5.0)
          << "overshoot " << d;
      EXPECT_LT(h.jerk.jumps_free, 20) << "overshoot " << d;
      EXPECT_EQ(h.summary.violations.total(), 0) << "overshoot " << d;
      EXPECT_EQ(h.summary.fallbacks, 0) << "overshoot " << d;
    }
  }
}

/// On the singular path at 21 overshoots past full extension (0.05 to 0.15
/// m, 5 mm apart), every controller ends within 1 cm of its start on at
/// least `min_back` of them, with no violation. Which branch the arm folds
/// back on, and whether it then stays caught between joint limits, depends
/// on small differences (the rounding of one QP changes it on some paths),
/// so the check is a rate over many paths with its margin: `min_back` sits
/// about 2.5 binomial deviations below the worst controller's rate over 41
/// such paths (docs/decisions.md, "The singular-path return rate").
void expect_back_at_the_start(const ControllerSettings& settings, int min_back) {
  for (ControllerKind kind : kKinds) {
    SCOPED_TRACE(to_string(kind));
    int back = 0;
    for (int i = 0; i <= 20; ++i) {
      const double d = 0.05 + 0.005 * i;
      const HardRun h = through_singularity(kind, d, settings);
      EXPECT_EQ(h.summary.violations.total(), 0) << "overshoot " << d;
      back += h.final_error < 0.01 ? 1 : 0;
    }
    EXPECT_GE(back, min_back) << "of 21 singular paths ended within 1 cm of the start";
  }
}

/// The defaults with the planner off (planner_horizon 0).
ControllerSettings planner_off() {
  ControllerSettings s;
  s.planner.horizon = 0.0;
  return s;
}
}  // namespace

// With the defaults (the planner on): out of reach the plan cannot keep the
// task, so its pull fades (planner_weight, "how well the plan keeps the
// task"); on the singular paths the targets move from plan to plan over
// planner_period instead of jumping at each replanning. hqp's one-step
// horizon follows each plan-to-plan move almost rigidly: its singular-path
// jerk is held to 10 rad/s^3.
TEST(HardTasks, OutOfReachAndSingularPathsAreSmooth) {
  expect_smooth_on_hard_tasks(ControllerSettings{}, 10.0);
}

// The same without the planner (planner_horizon 0): every controller under
// 5 rad/s^3 on every path (docs/formulation.md, "Error saturation", "Why
// these defaults"; the runs that motivated this, with and without the limit
// margin: CHANGELOG.md).
TEST(HardTasks, WithThePlannerOffOutOfReachAndSingularPathsAreSmooth) {
  expect_smooth_on_hard_tasks(planner_off(), 5.0);
}

// Back at the start after the singular path, with the defaults (hmpc's rate
// is the lowest of the three: docs/decisions.md).
TEST(HardTasks, SingularPathsEndBackAtTheStart) {
  expect_back_at_the_start(ControllerSettings{}, 6);
}

// The same without the planner.
TEST(HardTasks, WithThePlannerOffSingularPathsEndBackAtTheStart) {
  expect_back_at_the_start(planner_off(), 12);
}
