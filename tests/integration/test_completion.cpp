// Completion means what it says: a run whose every command is the braking
// fallback did not complete, even when its errors stay in tolerance (a
// reference that barely moves); the same run with working solvers does.
#include <gtest/gtest.h>

#include "hmpc/eval/run.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"

using namespace hmpc;

namespace {

/// Every solve reports infeasibility: every step is a fallback.
class FailingSolver final : public QpSolver {
 public:
  void setup(int n, int m, const QpSettings&) override {
    n_ = n;
    m_ = m;
  }
  QpStatus solve(const QpProblem&, QpResult& r) noexcept override {
    return r.status = QpStatus::Infeasible;
  }
  void reset() noexcept override {}
  QpBackend backend() const override { return QpBackend::DualActiveSet; }
};

// 2 mm in 0.6 s: inside the 10 mm completion tolerance even if the arm
// never moves.
TaskSpec tiny_task() {
  return parse_task(
      "waypoints:\n"
      "  - {position: [0, 0, 0]}\n"
      "  - {position: [0.002, 0, 0]}\n"
      "max_velocity: 0.05\n"
      "max_acceleration: 0.1\n",
      "tiny.yaml");
}

}  // namespace

TEST(Completion, AllFallbackRunIsNotCompletedEvenWithinTolerance) {
  const RobotModel model = load_robot("robots/B.yaml");
  const TaskSpec task = tiny_task();
  for (ControllerKind kind : {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp}) {
    SCOPED_TRACE(to_string(kind));
    RunOptions opt;
    opt.controller = kind;
    const RunResult ok = run_closed_loop(model, task, opt);
    EXPECT_TRUE(ok.summary.completed);
    EXPECT_EQ(ok.summary.fallbacks, 0);

    opt.solver_factory = [] { return std::make_unique<FailingSolver>(); };
    const RunResult r = run_closed_loop(model, task, opt);
    EXPECT_TRUE(r.summary.ran_to_end);
    EXPECT_EQ(r.summary.fallbacks, r.summary.steps);
    // The errors alone would say completed: the reference never left the tolerance.
    EXPECT_LT(r.summary.position_error[3].max, opt.completion_position_tolerance);
    EXPECT_FALSE(r.summary.completed);
  }
}

TEST(Completion, StopFlagEndsTheRunEarlyAndSaysSo) {
  const RobotModel model = load_robot("robots/B.yaml");
  const TaskSpec task = tiny_task();
  std::atomic<int> stop{15};
  RunOptions opt;
  opt.stop = &stop;
  const RunResult r = run_closed_loop(model, task, opt);
  EXPECT_TRUE(r.summary.interrupted);
  EXPECT_FALSE(r.summary.ran_to_end);
  EXPECT_FALSE(r.summary.completed);
  EXPECT_EQ(r.summary.steps, 0);
}

TEST(Completion, RunStepCountIsBoundedAndCheckedBeforeTheRun) {
  RunOptions opt;  // dt 0.01 s
  const TaskSpec spiral =
      parse_task("spiral: {radius: 0.05, pitch: 0.01, turns: 1, duration: 30}\n", "s.yaml");
  EXPECT_EQ(run_step_count(spiral, opt), 3001);
  const TaskSpec long_task =
      parse_task("spiral: {radius: 0.05, pitch: 0.01, turns: 1, duration: 20000}\n", "long.yaml");
  try {
    run_step_count(long_task, opt);
    ADD_FAILURE() << "2000001 steps accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "long.yaml");
    EXPECT_EQ(e.field(), "duration");
    EXPECT_NE(e.message().find("2000001 control steps of 0.01 s, more than the limit of 1000000"),
              std::string::npos)
        << e.message();
  }
  const RobotModel model = load_robot("robots/B.yaml");
  EXPECT_THROW(run_closed_loop(model, long_task, opt), InputError);
}
