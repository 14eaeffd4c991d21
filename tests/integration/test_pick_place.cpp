// Pick-and-place (paper section IV-B) in closed loop with default settings:
// both 5-DoF arms x both grasps complete every phase with zero joint-limit
// violations and a small tilt of the carried container; the priority switch
// at a phase boundary causes no jump in the commanded acceleration (a
// bounded one where the limit margin takes over a released joint); a grasp
// out of reach fails with a report naming the phase, without a crash or a
// limit violation.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "hmpc/eval/run.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/run_files.hpp"
#include "hmpc/io/task_file.hpp"

namespace hmpc {
namespace {

const std::filesystem::path kRoot = HMPC_SOURCE_DIR;

int column(const RunLog& log, const std::string& name) {
  for (std::size_t c = 0; c < log.columns.size(); ++c)
    if (log.columns[c] == name) return static_cast<int>(c);
  return -1;
}

// Largest |qddot_k - qddot_{k-1}| / dt (rad/s^3) over the steps within
// `window` steps of a change of the phase column.
double max_jerk_at_switches(const RunLog& log, int nv, double dt, int window, int* switches) {
  const int cp = column(log, "phase"), c0 = column(log, "qdd_0");
  double worst = 0;
  *switches = 0;
  for (int k = 1; k < log.steps; ++k) {
    if (log.data(k, cp) == log.data(k - 1, cp)) continue;
    ++*switches;
    for (int i = std::max(1, k - window); i < std::min(log.steps, k + window + 1); ++i)
      for (int j = 0; j < nv; ++j)
        worst = std::max(worst, std::abs(log.data(i, c0 + j) - log.data(i - 1, c0 + j)) / dt);
  }
  return worst;
}

struct Case {
  const char* robot;
  const char* task;
};

class PickPlace : public ::testing::TestWithParam<Case> {};

TEST_P(PickPlace, EveryPhaseCompletesWithinTheLimits) {
  const Case c = GetParam();
  const RobotModel model = load_robot(kRoot / c.robot);
  ASSERT_EQ(model.nv(), 5);  // non-redundant: the point of the experiment
  const TaskSpec task = load_task(kRoot / c.task);
  const RunOptions opt;  // hmpc, default settings
  const RunResult r = run_closed_loop(model, task, opt);
  const RunSummary& s = r.summary;

  EXPECT_TRUE(s.ran_to_end);
  EXPECT_TRUE(s.completed);
  EXPECT_TRUE(s.all_phases_completed) << "failed phase: " << s.failed_phase;
  EXPECT_EQ(s.failed_phase, "");
  ASSERT_EQ(s.phases.size(), task.phases.size());
  for (const PhaseSummary& p : s.phases) {
    EXPECT_TRUE(p.completed) << p.name;
    EXPECT_GT(p.steps, 0) << p.name;
    EXPECT_LE(p.max_high_position_error, opt.completion_position_tolerance) << p.name;
  }
  EXPECT_EQ(s.violations.total(), 0);
  EXPECT_LE(s.peak_qddot, model.limits().a_max.maxCoeff() + 1e-9);

  // The container is held from the grasp's close to the place's open and
  // stays upright within 1 degree (rx, ry are high-priority while it is held).
  ASSERT_EQ(s.gripper_events.size(), 2u);
  EXPECT_EQ(s.gripper_events[0].event, "close");
  EXPECT_EQ(s.gripper_events[1].event, "open");
  const double held_time = s.gripper_events[1].t - s.gripper_events[0].t;
  EXPECT_NEAR(s.held_steps * s.dt, held_time, 1.5 * s.dt);
  EXPECT_LT(s.max_tilt, 1.0 * M_PI / 180.0);
  EXPECT_LT(s.grasp_position_error, 1e-3);
  EXPECT_LT(s.place_position_error, 1e-3);
  // The log's held/tilt columns agree with the summary.
  const int ch = column(r.log, "held"), ct = column(r.log, "tilt");
  ASSERT_EQ(ch, static_cast<int>(r.log.columns.size()) - 2);  // appended at the end
  ASSERT_EQ(ct, static_cast<int>(r.log.columns.size()) - 1);
  int held = 0;
  double tilt = 0;
  for (int k = 0; k < r.log.steps; ++k) {
    held += r.log.data(k, ch) > 0.5;
    tilt = std::max(tilt, r.log.data(k, ct));
  }
  EXPECT_EQ(held, s.held_steps);
  EXPECT_DOUBLE_EQ(tilt, s.max_tilt);

  // Priority switches: no jump in the commanded acceleration. The largest
  // possible jump is 2 a_max / dt = 100 rad/s^3. With the defaults it stays
  // below 25 rad/s^3 across every switch: where a phase has held a joint
  // deep in its limit-margin band (P1's side place), the margin, and the
  // planner's band term (planner_margin_weight), lead it out once the phase
  // lets go; at the former band weight 0.1, before the plan's acceleration
  // weight, the retreat's switch broke this bound. The hierarchy's own switches, without the
  // margin, stay below 10 rad/s^3.
  int switches = 0;
  const double jerk = max_jerk_at_switches(r.log, model.nv(), s.dt, 5, &switches);
  EXPECT_EQ(switches, static_cast<int>(task.phases.size()) - 1);
  EXPECT_LT(jerk, 25.0);
  {
    RunOptions off = opt;
    off.settings.limit_margin.fraction = 0.0;
    const RunResult r0 = run_closed_loop(model, task, off);
    EXPECT_TRUE(r0.summary.all_phases_completed) << "margin off: " << r0.summary.failed_phase;
    int sw0 = 0;
    EXPECT_LT(max_jerk_at_switches(r0.log, model.nv(), s.dt, 5, &sw0), 10.0) << "margin off";
    EXPECT_EQ(sw0, switches);
  }

  // Summary JSON carries the per-phase report.
  const auto j = nlohmann::json::parse(summary_json(s));
  ASSERT_EQ(j["phases"].size(), task.phases.size());
  EXPECT_EQ(j["phases"][1]["name"], "grasp");
  EXPECT_TRUE(j["phases"][1]["completed"].get<bool>());
  EXPECT_TRUE(j["phases"][1]["position_error_m"]["norm"].contains("median"));
  EXPECT_TRUE(j["all_phases_completed"].get<bool>());
  EXPECT_TRUE(j["failed_phase"].is_null());
  EXPECT_DOUBLE_EQ(j["object"]["max_tilt_rad"].get<double>(), s.max_tilt);
  EXPECT_EQ(j["object"]["held_steps"].get<int>(), s.held_steps);
  EXPECT_TRUE(j["grasp_position_error_m"].is_number());
  EXPECT_TRUE(j["place_position_error_m"].is_number());
  EXPECT_TRUE(j.contains("position_error_m"));  // the existing keys stay
  EXPECT_TRUE(j.contains("joint_limit_violations"));
}

INSTANTIATE_TEST_SUITE_P(ArmsAndGrasps, PickPlace,
                         ::testing::Values(Case{"robots/P1.yaml", "tasks/pick_place_top.yaml"},
                                           Case{"robots/P1.yaml", "tasks/pick_place_side.yaml"},
                                           Case{"robots/P2.yaml", "tasks/pick_place_top.yaml"},
                                           Case{"robots/P2.yaml", "tasks/pick_place_side.yaml"}),
                         [](const ::testing::TestParamInfo<Case>& p) {
                           std::string r = std::filesystem::path(p.param.robot).stem().string();
                           std::string tk = std::filesystem::path(p.param.task).stem().string();
                           return r + "_" + tk.substr(tk.rfind('_') + 1);
                         });

TEST(PickPlace, GraspOutOfReachFailsWithAReport) {
  const RobotModel model = load_robot(kRoot / "robots/P1.yaml");
  const TaskSpec task = parse_task(
      "name: unreachable\n"
      "max_velocity: 0.5\n"
      "max_acceleration: 0.5\n"
      "phases:\n"
      "  - {name: approach, target: {position: [0.05, 0, 0]}, max_velocity: 0.05,\n"
      "     max_acceleration: 0.05, priorities: {high: [x, y, z], low: [rx, ry]}}\n"
      "  - {name: grasp, target: {position: [3.0, 0, -0.15]}, hold: 0.5, gripper: close,\n"
      "     priorities: {high: [x, y, z, rx, ry], low: []}}\n"
      "  - {name: lift, target: {position: [3.0, 0, 0]},\n"
      "     priorities: {high: [x, y, z, rx, ry], low: []}}\n",
      "unreachable.yaml");
  const RunResult r = run_closed_loop(model, task, RunOptions{});
  const RunSummary& s = r.summary;
  EXPECT_TRUE(s.ran_to_end);  // no crash, no rejected state: it reports
  EXPECT_FALSE(s.completed);
  EXPECT_FALSE(s.all_phases_completed);
  EXPECT_EQ(s.failed_phase, "grasp");
  ASSERT_EQ(s.phases.size(), 3u);
  EXPECT_TRUE(s.phases[0].completed);
  EXPECT_FALSE(s.phases[1].completed);
  EXPECT_GT(s.phases[1].first_violation_t, s.phases[1].t_begin);
  EXPECT_GT(s.phases[1].max_high_position_error, 1.0);  // it cannot get there
  EXPECT_GT(s.grasp_position_error, 1.0);
  EXPECT_EQ(s.violations.total(), 0);
  const auto j = nlohmann::json::parse(summary_json(s));
  EXPECT_EQ(j["failed_phase"], "grasp");
  EXPECT_FALSE(j["phases"][1]["completed"].get<bool>());
  EXPECT_TRUE(j["place_position_error_m"].is_null());  // no open event
}

}  // namespace
}  // namespace hmpc
