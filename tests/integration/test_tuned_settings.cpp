// The shipped tuned settings (settings/tuned/, from hmpc tune) on the
// training set (A-E x spiral, square; kinematic plant): no worse on the
// tuning objective than the controller's defaults, nor than the settings
// the tuning was asked to beat (hqp with regularisation_accel_fraction 1000
// and regularisation_velocity_fraction 3; mpc at each mpc_secondary_ratio
// from 1e-1 to 1e-4), and every training case completed without a violation.
#include <gtest/gtest.h>

#include <cstdio>

#include "hmpc/eval/tune.hpp"
#include "hmpc/io/data.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/settings_file.hpp"
#include "hmpc/io/task_file.hpp"

using namespace hmpc;

namespace {

struct Training {
  std::vector<RobotModel> robots;
  std::vector<TuneCase> cases;
  Training() {
    for (const char* r : {"A", "B", "C", "D", "E"})
      robots.push_back(load_robot(shipped_path(std::string("robots/") + r + ".yaml")));
    for (const auto& m : robots)
      for (const char* t : {"spiral", "square"})
        cases.push_back(
            {&m, load_task(shipped_path(std::string("tasks/") + t + ".yaml")), m.name() + "/" + t});
  }
};

const Training& training() {
  static const Training t;
  return t;
}

/// Objectives of `candidates` (the controller's defaults first: the bounds' source).
std::vector<double> objectives(ControllerKind kind, std::vector<ControllerSettings> candidates,
                               std::vector<std::vector<CaseScore>>* scores = nullptr) {
  candidates.insert(candidates.begin(), ControllerSettings{});
  RunOptions opt;
  opt.controller = kind;
  const auto s = score_cases(training().cases, candidates, opt, 2);
  const TuneObjective o;
  std::vector<double> bounds;
  for (const auto& c : s[0]) bounds.push_back((1.0 + o.secondary_slack) * c.low_median);
  std::vector<double> f;
  for (const auto& c : s) f.push_back(tune_objective(c, bounds, o));
  std::printf("%s objectives (defaults first):", to_string(kind));
  for (double v : f) std::printf(" %.4f", v);
  std::printf("\n");
  if (scores) *scores = s;
  return f;
}

ControllerSettings shipped(ControllerKind kind) {
  return load_controller_settings(
      shipped_path(std::string("settings/tuned/") + to_string(kind) + ".yaml"));
}

void expect_feasible(const std::vector<CaseScore>& s) {
  for (std::size_t c = 0; c < s.size(); ++c) {
    EXPECT_TRUE(s[c].completed) << training().cases[c].label;
    EXPECT_EQ(s[c].violations, 0) << training().cases[c].label;
  }
}

}  // namespace

TEST(TunedSettings, HqpBeatsItsDefaultsAndTheQuotedRelaxedRegularisation) {
  ControllerSettings relaxed;
  relaxed.regularisation.accel_fraction = 1000;
  relaxed.regularisation.velocity_fraction = 3;
  std::vector<std::vector<CaseScore>> s;
  const auto f = objectives(ControllerKind::Hqp, {shipped(ControllerKind::Hqp), relaxed}, &s);
  EXPECT_LE(f[1], f[0]);
  EXPECT_LE(f[1], f[2]);
  expect_feasible(s[1]);
}

TEST(TunedSettings, MpcBeatsItsDefaultsAndEverySecondaryRatioFromTenthToTenThousandth) {
  std::vector<ControllerSettings> c{shipped(ControllerKind::Mpc)};
  for (double r : {1e-1, 1e-2, 1e-3, 1e-4}) {
    ControllerSettings s;
    s.task.mpc_secondary_ratio = r;
    c.push_back(s);
  }
  std::vector<std::vector<CaseScore>> s;
  const auto f = objectives(ControllerKind::Mpc, c, &s);
  for (std::size_t i = 0; i < f.size(); ++i)
    if (i != 1) {
      EXPECT_LE(f[1], f[i]) << "candidate " << i;
    }
  expect_feasible(s[1]);
}

TEST(TunedSettings, HmpcBeatsItsDefaults) {
  std::vector<std::vector<CaseScore>> s;
  const auto f = objectives(ControllerKind::Hmpc, {shipped(ControllerKind::Hmpc)}, &s);
  EXPECT_LE(f[1], f[0]);
  expect_feasible(s[1]);
}
