// The step's deadline (issue: the step keeps its deadline): the planner's
// work in slices (PlanWorkspace::begin / advance give plan_from's plan bit
// for bit however the work is split; PlannerMode::Sliced runs are
// deterministic), the time budget (DeadlineSettings: a step that cannot
// keep it degrades inside the viable bounds and is counted, never silent),
// and what the run files and `hmpc bench --json` report of it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "hmpc/control/controller.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/run_files.hpp"
#include "hmpc/io/settings_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/planning/trajectory_optimizer.hpp"
#include "support/run_cli.hpp"

using namespace hmpc;

namespace {

bool same_bits(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

/// The shipped spiral's first `seconds` (its radius, pitch and speed; 30 s
/// for its two turns), for short runs.
TaskSpec short_spiral(double seconds) {
  const auto path =
      hmpc::testing::temp_path("deadline_spiral_" + std::to_string(seconds) + ".yaml");
  std::ofstream f(path);
  f << "name: spiral\nframe: start\npriorities: {high: [x, y, z], low: [rx, ry, rz]}\n"
    << "spiral: {radius: 0.08, pitch: 0.04, turns: " << 2.0 * seconds / 30.0
    << ", axis: [0, 0, 1], duration: " << seconds << "}\n";
  f.close();
  return load_task(path);
}

}  // namespace

// begin() then advance(b) until it returns true is plan_from, bit for bit,
// for every split b of the work; an interrupted one keeps a plan inside the
// limits and says so.
TEST(SlicedPlan, BeginAdvanceGivesPlanFromBitForBitHoweverTheWorkIsSplit) {
  for (const char* robot : {"D", "panda"}) {
    SCOPED_TRACE(robot);
    const RobotModel model = load_robot(std::string("robots/") + robot + ".yaml");
    const TaskReference ref = home_anchored_reference(model, load_task("tasks/spiral.yaml"));
    const JointLimits limits = model.limits();
    const double dt = 0.1;
    const int steps = 21;
    PlanSettings settings;
    settings.max_iterations = 15;
    PlanStart start;
    start.t0 = 1.0;  // a start inside the spiral, away from rest at home
    start.q0 = model.home();
    start.v0 = Vector::Zero(model.nv());
    const TrajectoryPlan whole = plan_from(model, ref, limits, dt, steps, settings, start);
    ASSERT_GE(whole.info.iterations, 3) << "a plan of one or two QPs proves little";
    PlanWorkspace ws(model, steps);
    TrajectoryPlan sliced = whole;
    for (const long budget : {1L, 2L, 3L, 7L, 64L, std::numeric_limits<long>::max()}) {
      SCOPED_TRACE(budget);
      sliced.q.setZero();
      sliced.v.setZero();
      sliced.a.setZero();
      ws.begin(ref, limits, dt, settings, start, sliced);
      EXPECT_TRUE(ws.active());
      long calls = 0;
      while (!ws.advance(budget)) ++calls;
      EXPECT_FALSE(ws.active());
      // The work counted is what the calls could hold: the begin's unit and
      // at most `budget` per call.
      if (budget < 1000) {
        EXPECT_GE((calls + 1) * budget + 1, ws.work());
      }
      EXPECT_TRUE(same_bits(sliced.q, whole.q));
      EXPECT_TRUE(same_bits(sliced.v, whole.v));
      EXPECT_TRUE(same_bits(sliced.a, whole.a));
      EXPECT_EQ(sliced.info.status, whole.info.status);
      EXPECT_EQ(sliced.info.iterations, whole.info.iterations);
      EXPECT_EQ(sliced.info.accepted, whole.info.accepted);
      EXPECT_EQ(sliced.info.qp_inexact, whole.info.qp_inexact);
      EXPECT_EQ(sliced.info.cost, whole.info.cost);  // exact, not near
    }
    // Interrupted after a few units: the last accepted iterate, inside the
    // limits, its cost never above the start's.
    ws.begin(ref, limits, dt, settings, start, sliced);
    while (!ws.advance(1000)) {
    }
    const long whole_work = ws.work();
    ws.begin(ref, limits, dt, settings, start, sliced);
    ws.advance(whole_work / 2);
    ASSERT_TRUE(ws.active());
    ws.interrupt();
    EXPECT_FALSE(ws.active());
    EXPECT_EQ(sliced.info.status, PlanStatus::Interrupted);
    EXPECT_LE(sliced.info.cost, sliced.info.initial_cost);
    for (int k = 0; k < steps; ++k)
      for (int j = 0; j < model.nv(); ++j) {
        EXPECT_GE(sliced.q(j, k), limits.q_min[j] - 1e-9);
        EXPECT_LE(sliced.q(j, k), limits.q_max[j] + 1e-9);
      }
  }
}

// PlannerMode::Sliced counts the planner's latency in periods, not in wall
// time: the same run twice gives the same log (every column but the step's
// wall time). Without a budget, so that no decision depends on the clock
// (with DeadlineSettings::degrade, only a step that degrades or defers
// could differ, and the summary counts those).
TEST(SlicedPlan, TheSameRunTwiceGivesTheSameLog) {
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskSpec task = short_spiral(6.0);
  for (const PlanStartMode start : {PlanStartMode::State, PlanStartMode::Prediction}) {
    SCOPED_TRACE(to_string(start));
    RunOptions opt;
    opt.settings.planner.mode = PlannerMode::Sliced;
    ASSERT_GT(opt.settings.planner.horizon, 0.0);
    opt.settings.planner.start = start;
    ASSERT_FALSE(opt.settings.deadline.degrade);  // the default: nothing reads the clock
    const RunResult a = run_closed_loop(model, task, opt);
    const RunResult b = run_closed_loop(model, task, opt);
    ASSERT_EQ(a.log.columns, b.log.columns);
    ASSERT_EQ(a.log.data.rows(), b.log.data.rows());
    int compared = 0;
    for (std::size_t c = 0; c < a.log.columns.size(); ++c) {
      if (a.log.columns[c] == "solve_us") continue;
      EXPECT_TRUE(same_bits(a.log.data.col(static_cast<Eigen::Index>(c)),
                            b.log.data.col(static_cast<Eigen::Index>(c))))
          << a.log.columns[c];
      ++compared;
    }
    EXPECT_GT(compared, 10);
    EXPECT_TRUE(a.summary.completed);
    EXPECT_EQ(a.summary.degraded_skipped_low_level + a.summary.degraded_last_plan, 0);
    EXPECT_EQ(a.summary.planner_deferred, 0);
  }
}

// A budget no step can keep (1e-6 periods, 10 ns at 100 Hz): every step is
// reported as a miss, the steps degrade to the last plan's command or a
// brake, and every command keeps the limits (no violation on the kinematic
// plant); summary.json carries the counts.
TEST(Deadline, ABudgetNoStepCanKeepDegradesInsideTheLimitsAndIsCounted) {
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskSpec task = short_spiral(3.0);
  for (const ControllerKind kind :
       {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp}) {
    SCOPED_TRACE(to_string(kind));
    RunOptions opt;
    opt.controller = kind;
    opt.settings.deadline.budget = 1e-6;
    opt.settings.deadline.degrade = true;
    const RunResult r = run_closed_loop(model, task, opt);
    const RunSummary& s = r.summary;
    EXPECT_TRUE(s.ran_to_end);
    EXPECT_EQ(s.deadline_misses, s.steps);  // never a silent overrun
    EXPECT_GT(s.degraded_last_plan, s.steps / 2);
    EXPECT_EQ(s.violations.total(), 0);
    EXPECT_DOUBLE_EQ(s.deadline_budget, 1e-6 * opt.settings.dt);
    // The log's status column: 100 x ControlStatus + DeadlineAction.
    const auto& cols = r.log.columns;
    const auto it = std::find(cols.begin(), cols.end(), "status");
    ASSERT_NE(it, cols.end());
    const Eigen::Index c = it - cols.begin();
    int last_plan = 0;
    for (Eigen::Index k = 0; k < r.log.data.rows(); ++k)
      last_plan += r.log.data(k, c) == 100.0 * static_cast<int>(ControlStatus::Degraded) +
                                           static_cast<int>(DeadlineAction::LastPlan);
    EXPECT_EQ(last_plan, s.degraded_last_plan);
    const nlohmann::json j = nlohmann::json::parse(summary_json(s));
    EXPECT_EQ(j.at("deadline_misses").get<int>(), s.deadline_misses);
    EXPECT_EQ(j.at("deadline").at("misses").get<int>(), s.deadline_misses);
    EXPECT_EQ(j.at("deadline").at("degraded").at("last_plan").get<int>(), s.degraded_last_plan);
    EXPECT_DOUBLE_EQ(j.at("deadline").at("budget_s").get<double>(), s.deadline_budget);
  }
}

// The controller's own output: a degraded step says what it left out, its
// command is finite, and deadline_miss is set on every step of an
// impossible budget and on none without a budget.
TEST(Deadline, EachStepReportsItsMissAndWhatItLeftOut) {
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskReference ref = home_anchored_reference(model, load_task("tasks/spiral.yaml"));
  for (const double budget : {0.0, 1e-6}) {
    SCOPED_TRACE(budget);
    ControllerSettings s;
    s.deadline.budget = budget;
    s.deadline.degrade = true;
    auto c = make_controller(ControllerKind::Hmpc, model, s);
    ControlOutput out;
    out.qddot = Vector::Zero(model.nv());
    const Vector q = model.home(), v = Vector::Zero(model.nv());
    int misses = 0, degraded = 0;
    for (int k = 0; k < 50; ++k) {
      c->step(k * s.dt, q, v, ref, out);
      misses += out.deadline_miss;
      if (out.status == ControlStatus::Degraded) {
        ++degraded;
        EXPECT_NE(out.deadline, DeadlineAction::None);
      } else {
        EXPECT_EQ(out.deadline, DeadlineAction::None);
      }
      EXPECT_TRUE(out.qddot.allFinite());
      EXPECT_NE(out.status, ControlStatus::RejectedState) << k;
    }
    EXPECT_EQ(misses, budget > 0 ? 50 : 0);
    if (budget > 0) {
      EXPECT_GT(degraded, 25);
    } else {
      EXPECT_EQ(degraded, 0);
    }
  }
}

// `hmpc bench --json`: p99, p99.9 and max of every controller and of every
// stage, and the deadline misses (a short task: the fields, not the times).
TEST(Deadline, BenchJsonHasTheTailsPerControllerAndPerStage) {
  const auto task = hmpc::testing::temp_path("deadline_short_task.yaml");
  const auto json = hmpc::testing::temp_path("deadline_bench.json");
  {
    std::ofstream f(task);
    f << "spiral: {radius: 0.02, pitch: 0.01, turns: 1, duration: 0.5}\n";
  }
  std::string o, e;
  ASSERT_EQ(hmpc::testing::run_cli_argv({"bench", "--robot", "robots/D.yaml", "--task",
                                         task.string(), "--json", json.string()},
                                        &o, &e, "deadline"),
            0)
      << e;
  std::ifstream f(json);
  const nlohmann::json j = nlohmann::json::parse(f);
  for (const char* c : {"hmpc", "mpc", "hqp"}) {
    SCOPED_TRACE(c);
    const auto& r = j.at("results").at(c);
    for (const char* k : {"median_us", "p99_us", "p999_us", "max_us"})
      EXPECT_TRUE(r.at(k).is_number()) << k;
    EXPECT_LE(r.at("p99_us").get<double>(), r.at("p999_us").get<double>());
    EXPECT_LE(r.at("p999_us").get<double>(), r.at("max_us").get<double>());
    EXPECT_TRUE(r.at("deadline_misses").is_number_integer());
    const auto& stages = j.at("stage_us").at(c);
    for (const char* stage : kStageNames) {
      const auto& st = stages.at(stage);
      for (const char* k : {"median_us", "p99_us", "p999_us", "max_us"})
        EXPECT_TRUE(st.at(k).is_number()) << stage << " " << k;
    }
  }
}

// The shipped 1 kHz configuration (settings/1khz.yaml) on the MuJoCo
// plant, with the planner, on D and the Panda: the spiral's first 3 s
// complete without a limit violation, with the budget's misses counted.
// The run keeps every setting of the file but step_degrade: degrading reads
// the wall clock, so whether a step degrades depends on the machine (under
// the sanitizers nearly every 1 ms step would), and the outcome would too.
// What a degraded step does is checked by the tests above with a budget no
// step can keep; docs/performance.md, "1 kHz", has the whole spiral's
// figures with the file as shipped.
TEST(Deadline, TheShipped1kHzSettingsCompleteOnTheMujocoPlant) {
  const ControllerSettings s = load_controller_settings("settings/1khz.yaml");
  ASSERT_DOUBLE_EQ(s.dt, 0.001);
  ASSERT_GT(s.planner.horizon, 0.0);
  ASSERT_EQ(s.planner.mode, PlannerMode::Sliced);
  ASSERT_DOUBLE_EQ(s.deadline.budget, 0.5);
  ASSERT_TRUE(s.deadline.degrade);
  const TaskSpec task = short_spiral(3.0);
  for (const char* robot : {"D", "panda"}) {
    SCOPED_TRACE(robot);
    const RobotModel model = load_robot(std::string("robots/") + robot + ".yaml");
    RunOptions opt;
    opt.settings = s;
    opt.settings.deadline.degrade = false;
    opt.plant = PlantKind::Mujoco;
    const RunResult r = run_closed_loop(model, task, opt);
    EXPECT_TRUE(r.summary.completed);
    EXPECT_EQ(r.summary.violations.total(), 0);
    EXPECT_EQ(r.summary.steps, 3001);
    EXPECT_DOUBLE_EQ(r.summary.deadline_budget, 0.5e-3);
    EXPECT_GE(r.summary.deadline_misses, 0);
    EXPECT_LE(r.summary.deadline_misses, r.summary.steps);
    std::printf(
        "%s at 1 kHz, MuJoCo plant, 3 s, step_degrade off: %d deadline misses, %d "
        "degraded, %d slices deferred\n",
        robot, r.summary.deadline_misses,
        r.summary.degraded_skipped_low_level + r.summary.degraded_last_plan,
        r.summary.planner_deferred);
  }
}
