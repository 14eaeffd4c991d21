// The real arms of example-robot-data, loaded as their URDFs give them (no
// hand-picked home: the home rule chooses it), through the same closed-loop
// fixture on the spiral and the square with the same default settings:
// hmpc completes both with no violation and no fallback, with a median
// high-priority position error under 0.1 mm (the oracle bar's absolute
// form);
// mpc and hqp keep every joint limit (whether they complete is measured, not promised).
#include <gtest/gtest.h>

#include <string>
#include <tuple>
#include <vector>

#include "hmpc/eval/run.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "support/shipped_robot.hpp"

using namespace hmpc;

namespace {
const std::vector<std::string> kRealArms = {"ur3",   "ur5",       "ur10",        "panda",
                                            "so100", "tiago_arm", "baxter_left", "kinova_j2s6s200"};
// The arms whose robot files give no home (the others predate the rule).
const std::vector<std::string> kRuleHomes = {"ur3",       "ur10",        "so100",
                                             "tiago_arm", "baxter_left", "kinova_j2s6s200"};

const RobotModel& robot(const std::string& name) { return hmpc::testing::shipped_robot(name); }

RunSummary run(const std::string& arm, const std::string& task, ControllerKind kind,
               const ControllerSettings& settings = {}) {
  RunOptions opt;
  opt.controller = kind;
  opt.settings = settings;
  return run_closed_loop(robot(arm), load_task("tasks/" + task + ".yaml"), opt).summary;
}
}  // namespace

TEST(RealArms, EveryRobotFileWithoutAHomeGetsTheRulesOne) {
  for (const std::string& arm : kRuleHomes) {
    EXPECT_TRUE(robot(arm).home_chosen()) << arm;
    EXPECT_EQ(robot(arm).home(), load_robot("robots/" + arm + ".yaml").home()) << arm;
  }
  EXPECT_FALSE(robot("ur5").home_chosen());
  // The SO-100's joint "gripper" shares its name with a link, and is off
  // the chain to that link: locked.
  EXPECT_EQ(robot("so100").nv(), 5);
  EXPECT_EQ(robot("so100").locked_joints(), (std::vector<std::string>{"gripper"}));
  // TIAGo's torso lift is on the chain, locked by the file; the arm has 7 joints.
  EXPECT_EQ(robot("tiago_arm").nv(), 7);
  EXPECT_EQ(robot("tiago_arm").joint_names().front(), "arm_1_joint");
}

class RealArmLoop
    : public ::testing::TestWithParam<std::tuple<std::string, std::string, ControllerKind>> {};

TEST_P(RealArmLoop, KeepsEveryLimitAndHmpcCompletes) {
  const auto& [arm, task, kind] = GetParam();
  const RunSummary s = run(arm, task, kind);
  EXPECT_TRUE(s.ran_to_end);
  EXPECT_EQ(s.violations.position, 0);
  EXPECT_EQ(s.violations.velocity, 0);
  EXPECT_EQ(s.violations.acceleration, 0);
  if (kind == ControllerKind::Hmpc) {
    EXPECT_TRUE(s.completed) << arm << " " << task << ": max position error "
                             << s.position_error[3].max << " m";
    EXPECT_EQ(s.fallbacks, 0);
    EXPECT_LT(s.position_error[3].median, 1e-4) << arm << " " << task << ": median, m";
  }
}

INSTANTIATE_TEST_SUITE_P(
    RealArms, RealArmLoop,
    ::testing::Combine(::testing::ValuesIn(kRealArms), ::testing::Values("spiral", "square"),
                       ::testing::Values(ControllerKind::Hmpc, ControllerKind::Mpc,
                                         ControllerKind::Hqp)),
    [](const auto& param_info) {
      return std::get<0>(param_info.param) + "_" + std::get<1>(param_info.param) + "_" +
             to_string(std::get<2>(param_info.param));
    });
