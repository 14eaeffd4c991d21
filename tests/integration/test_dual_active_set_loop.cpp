// hmpc's closed loop on the shipped morphologies A-E with the dual active-set
// QP backend against the same loop with qpOASES (the default): the spiral
// completes with no fallback, inside the limits, and the tracking error is
// that of the qpOASES run within a few per cent.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "hmpc/eval/run.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/random_arm.hpp"
#include "hmpc/task/trajectory.hpp"

using namespace hmpc;

namespace {

RunSummary run(const std::string& robot, QpBackend backend) {
  const RobotModel model = load_robot("robots/" + robot + ".yaml");
  const TaskSpec task = load_task("tasks/spiral.yaml");
  RunOptions opt;
  opt.controller = ControllerKind::Hmpc;
  opt.backend = backend;
  return run_closed_loop(model, task, opt).summary;
}

class DualActiveSetLoop : public ::testing::TestWithParam<std::string> {};

TEST_P(DualActiveSetLoop, SpiralMatchesTheQpOasesRunWithoutFallbacks) {
  const std::string robot = GetParam();
  const RunSummary das = run(robot, QpBackend::DualActiveSet);
  const RunSummary ref = run(robot, QpBackend::QpOases);
  EXPECT_TRUE(das.ran_to_end);
  EXPECT_TRUE(das.completed) << robot;
  EXPECT_EQ(das.fallbacks, 0) << robot;
  EXPECT_EQ(das.violations.total(), 0) << robot;
  const double med = das.position_error[3].median, med_ref = ref.position_error[3].median;
  const double mx = das.position_error[3].max, mx_ref = ref.position_error[3].max;
  EXPECT_NEAR(med, med_ref, 0.03 * med_ref + 1e-6) << robot;
  EXPECT_NEAR(mx, mx_ref, 0.05 * mx_ref + 1e-6) << robot;
  std::printf(
      "[%s] median |e_p| das %.6e qpoases %.6e; max das %.6e qpoases %.6e; fallbacks das %d "
      "qpoases %d; solve us median das %.1f qpoases %.1f; max iters das %d qpoases %d\n",
      robot.c_str(), med, med_ref, mx, mx_ref, das.fallbacks, ref.fallbacks,
      das.solve_time_us.median, ref.solve_time_us.median, das.qp_iterations_max,
      ref.qp_iterations_max);
}

INSTANTIATE_TEST_SUITE_P(RobotsAtoE, DualActiveSetLoop, ::testing::Values("A", "B", "C", "D", "E"),
                         [](const auto& param_info) { return std::string(param_info.param); });

// Slow (minutes): the random-arm sweep (seed 1, as `hmpc sweep`) with both
// backends, for docs/qp.md. Run with --gtest_also_run_disabled_tests;
// HMPC_SWEEP_ARMS (default 200) arms from index HMPC_SWEEP_FIRST (default 0).
TEST(DualActiveSetSweep, DISABLED_RandomArmsFallbacks) {
  const char* env = std::getenv("HMPC_SWEEP_ARMS");
  const char* first_env = std::getenv("HMPC_SWEEP_FIRST");
  const int count = env ? std::atoi(env) : 200;
  const int first = first_env ? std::atoi(first_env) : 0;
  long fb[2] = {0, 0}, done[2] = {0, 0}, arms_with_fb[2] = {0, 0}, viol[2] = {0, 0};
  const QpBackend backends[2] = {QpBackend::QpOases, QpBackend::DualActiveSet};
  for (int i = first; i < first + count; ++i) {
    const RandomArm arm = make_random_arm(1, static_cast<std::uint64_t>(i), RandomArmOptions{},
                                          "arm_" + std::to_string(i));
    const TaskSpec spec = make_spiral_task_for_reach(arm.model.reach());
    RunSummary s[2];
    for (int b = 0; b < 2; ++b) {
      RunOptions opt;
      opt.backend = backends[b];
      s[b] = run_closed_loop(arm.model, spec, opt).summary;
      fb[b] += s[b].fallbacks;
      arms_with_fb[b] += s[b].fallbacks > 0;
      done[b] += s[b].completed;
      viol[b] += s[b].violations.total();
    }
    if (s[0].fallbacks + s[1].fallbacks > 0 || s[0].completed != s[1].completed)
      std::printf("arm %d (%d dof): completed %d / %d, fallbacks %d / %d, max |e_p| %.3e / %.3e\n",
                  i, arm.model.nv(), s[0].completed, s[1].completed, s[0].fallbacks, s[1].fallbacks,
                  s[0].position_error[3].max, s[1].position_error[3].max);
    for (int b = 0; b < 2; ++b)
      for (int k = 1; k < static_cast<int>(FallbackReason::Count); ++k)
        if (s[b].fallback_reasons[k] > 0)
          std::printf("  %s: %s x %d\n", to_string(backends[b]),
                      to_string(static_cast<FallbackReason>(k)), s[b].fallback_reasons[k]);
  }
  for (int b = 0; b < 2; ++b)
    std::printf("[%s] %d arms: completed %ld, violations %ld, fallbacks %ld in %ld arms\n",
                to_string(backends[b]), count, done[b], viol[b], fb[b], arms_with_fb[b]);
  EXPECT_EQ(viol[1], 0);
}

}  // namespace
