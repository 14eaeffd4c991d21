// hmpc's closed loop on the shipped morphologies A-E with the dual active-set
// QP backend against the same loop with qpOASES (the default): the spiral
// completes with no fallback, inside the limits, and the tracking error is
// that of the qpOASES run within a few per cent.
#include <gtest/gtest.h>

#include <cstdio>

#include "hmpc/eval/run.hpp"

using namespace hmpc;

namespace {

RunSummary run(const std::string& robot, QpBackend backend) {
  const RobotModel model = RobotModel::from_file("robots/" + robot + ".yaml");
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

}  // namespace
