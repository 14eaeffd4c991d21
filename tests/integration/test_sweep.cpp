// hmpc sweep: random modular arms are valid and reproducible from the seed;
// the sweep's summary.json has the promised fields, zero limit violations,
// and the same seed gives the same summary; the limit margin keeps arms the
// margin-off controller loses at a joint limit; the soak run (--long) keeps
// its memory flat over 10^4 steps.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <utility>

#include "hmpc/eval/run.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/robot/random_arm.hpp"
#include "hmpc/task/trajectory.hpp"
#include "support/run_cli.hpp"

namespace fs = std::filesystem;
using namespace hmpc;

namespace {
int run(const std::string& args, std::string* output = nullptr) {
  return hmpc::testing::run_cli(args, output, "sweep");
}

fs::path fresh_dir(const std::string& name) { return hmpc::testing::fresh_temp_dir("sweep", name); }

nlohmann::json read_json(const fs::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

/// The summary without its wall-clock part.
nlohmann::json deterministic(nlohmann::json j) {
  j.erase("timing");
  return j;
}

bool built_with_asan() {
#if defined(__SANITIZE_ADDRESS__)
  return true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  return true;
#endif
#endif
  return false;
}
/// Arm `index` of the seed-1 sweep (its default arms: 4-7 DoF, random
/// limits) and the spiral scaled to its reach, as `hmpc sweep` runs them.
struct SweepArm {
  RandomArm arm;
  TaskSpec task;
};
SweepArm seed1_arm(int index) {
  RandomArmOptions ro;
  ro.random_limits = true;
  RandomArm arm = make_random_arm(1, static_cast<std::uint64_t>(index), ro, "arm");
  TaskSpec task = make_spiral_task_for_reach(arm.model.reach());
  return {std::move(arm), std::move(task)};
}

}  // namespace

TEST(RandomArm, ArmsAreValidNonSingularAndReproducible) {
  RandomArmOptions o;
  std::set<std::string> distinct;
  std::set<int> dofs;
  for (std::uint64_t i = 0; i < 40; ++i) {
    const RandomArm a = make_random_arm(11, i, o, "arm");
    const RandomArm b = make_random_arm(11, i, o, "arm");
    EXPECT_EQ(describe_modules(a.modules), describe_modules(b.modules)) << i;
    EXPECT_EQ(a.home, b.home) << i;
    distinct.insert(describe_modules(a.modules));
    const int n = a.model.nv();
    dofs.insert(n);
    EXPECT_GE(n, o.dof_min);
    EXPECT_LE(n, o.dof_max);
    EXPECT_EQ(a.modules.back().type, ModuleType::EndEffector);
    EXPECT_TRUE(a.modules.front().is_active());
    for (const Module& m : a.modules) {
      EXPECT_GE(m.twist_deg, -180.0);
      EXPECT_LE(m.twist_deg, 180.0);
      if (m.type == ModuleType::Link) {
        EXPECT_GE(m.length, o.link_min - 1e-12);
        EXPECT_LE(m.length, o.link_max + 1e-12);
      }
    }
    // Home inside the limits, and as non-singular as claimed.
    const auto& L = a.model.limits();
    for (int j = 0; j < n; ++j) {
      EXPECT_LE(std::abs(a.home[j]), o.home_range);
      EXPECT_LT(a.home[j], L.q_max[j]);
      EXPECT_GT(a.home[j], L.q_min[j]);
    }
    KinematicsData kin(a.model);
    compute_pose_jacobian(a.model, kin, a.model.home());
    const double sigma = smallest_singular_value(kin.J, 0, 3);
    EXPECT_NEAR(sigma, a.sigma_min, 1e-12);
    EXPECT_GE(sigma / (a.model.reach() / 1.3), o.min_sigma) << describe_modules(a.modules);
    // The YAML form re-loads to the same chain.
    EXPECT_NE(modules_to_yaml(a.modules).find("end_effector"), std::string::npos);
  }
  EXPECT_GE(distinct.size(), 35u) << "random orders should rarely repeat";
  EXPECT_GE(dofs.size(), 3u);
  // Another seed, other arms.
  EXPECT_NE(describe_modules(make_random_arm(12, 0, o, "x").modules) +
                describe_modules(make_random_arm(12, 1, o, "x").modules),
            describe_modules(make_random_arm(11, 0, o, "x").modules) +
                describe_modules(make_random_arm(11, 1, o, "x").modules));
}

TEST(RandomArm, RandomLimitsAreAsymmetricReproducibleAndHoldTheHome) {
  RandomArmOptions o;
  o.random_limits = true;
  int asymmetric = 0, joints = 0;
  for (std::uint64_t i = 0; i < 20; ++i) {
    const RandomArm a = make_random_arm(3, i, o, "arm");
    const RandomArm b = make_random_arm(3, i, o, "arm");
    ASSERT_EQ(a.position_limits, b.position_limits) << i;
    EXPECT_EQ(a.home, b.home) << i;
    const int n = a.model.nv();
    ASSERT_EQ(a.position_limits.size(), static_cast<std::size_t>(n));
    const auto& L = a.model.limits();
    for (int j = 0; j < n; ++j) {
      const auto [lo, hi] = a.position_limits[static_cast<std::size_t>(j)];
      EXPECT_EQ(L.q_min[j], lo);  // the model runs with the drawn limits
      EXPECT_EQ(L.q_max[j], hi);
      EXPECT_GE(lo, -DefaultLimits::position);
      EXPECT_LE(hi, DefaultLimits::position);
      EXPECT_GE(hi - lo, o.limit_width_min - 1e-12);
      // The home lies in the middle half of the range.
      EXPECT_GE(a.home[j], lo + 0.25 * (hi - lo) - 1e-12);
      EXPECT_LE(a.home[j], lo + 0.75 * (hi - lo) + 1e-12);
      asymmetric += std::abs(lo + hi) > 0.1;
      ++joints;
    }
  }
  EXPECT_GT(asymmetric, joints / 2);
  o.limit_width_min = 0;
  EXPECT_THROW(make_random_arm(1, 0, o, "x"), std::invalid_argument);
}

TEST(Sweep, OracleClassifiesEveryArmNotCompleted) {
  // A task no 4-DoF arm can follow (3 m away in 2 s): nothing completes,
  // and the oracle cannot either: every arm is infeasible.
  const fs::path d = fresh_dir("oracle");
  const fs::path task = d.parent_path() / "far_task.yaml";
  {
    std::ofstream f(task);
    f << "waypoints:\n  - {position: [0, 0, 0]}\n  - {position: [3, 0, 0]}\n"
         "max_velocity: 2\nmax_acceleration: 4\n";
  }
  std::string text;
  ASSERT_EQ(run("sweep --count 2 --dof-min 4 --dof-max 4 --seed 2 --oracle --task " +
                    task.string() + " --out " + d.string(),
                &text),
            0)
      << text;
  const auto j = read_json(d / "summary.json");
  EXPECT_EQ(j["limits"], "random");
  ASSERT_TRUE(j["classes"].is_object());
  EXPECT_EQ(j["classes"]["completed"], 0);
  EXPECT_EQ(j["classes"]["infeasible"], 2);
  for (const auto& arm : j["arms"]) {
    EXPECT_EQ(arm["class"], "infeasible");
    EXPECT_FALSE(arm["oracle"]["completed"].get<bool>());
    EXPECT_EQ(arm["oracle"]["joint_limit_violations"], 0);
    EXPECT_EQ(arm["position_limits"].size(), 4u);
  }
  // The oracle needs the kinematic plant.
  EXPECT_EQ(run("sweep --count 1 --oracle --plant mujoco --out " + fresh_dir("oracle_mj").string(),
                &text),
            2)
      << text;
  EXPECT_NE(text.find("--oracle"), std::string::npos) << text;
}

// The look-ahead limit margin (docs/formulation.md, "Limit margin") keeps
// the path on arms where, without it, the secondary task drives a joint into
// a position limit the spiral needs later: arms 39 and 136 of the seed-1
// sweep, which the oracle completes. The planner (on by default) keeps them
// too, so the margin is tested alone, with the planner off: with it they
// complete; with limit_margin_fraction 0 they are lost, a joint at its limit
// at the worst error.
TEST(Sweep, LimitMarginKeepsArmsThatLoseThePathAtAJointLimitWithoutIt) {
  for (const int index : {39, 136}) {
    SCOPED_TRACE("arm " + std::to_string(index));
    const auto [arm, task] = seed1_arm(index);
    RunOptions opt;
    opt.settings.planner.horizon = 0.0;
    const RunResult on = run_closed_loop(arm.model, task, opt);
    EXPECT_TRUE(on.summary.completed) << "max error " << on.summary.position_error[3].max << " m";
    EXPECT_EQ(on.summary.violations.total(), 0);
    opt.settings.limit_margin.fraction = 0.0;
    const RunResult off = run_closed_loop(arm.model, task, opt);
    EXPECT_FALSE(off.summary.completed);
    EXPECT_EQ(off.summary.violations.total(), 0);
    const RunDiagnosis d = diagnose_run(arm.model, off);
    EXPECT_LT(d.worst_limit_distance, 1e-3) << "joint " << d.worst_limit_joint;
  }
}

// The planner (planner_horizon, docs/formulation.md, "Planner") keeps the
// path on arms whose 0.1 s horizon does not see a slow joint's long
// acceleration coming: arms 64, 96, 150 and 173 of the seed-1 sweep, the
// arms lost with the planner off (96, 150 and 173 by hmpc's high level
// alone too), which the oracle completes. With the default planner all
// four complete, within the limits and without a fallback; mpc takes the
// same settings, and its plan is the same problem's. The whole sweep's bar
// (no arm lost that the oracle completes) is scripts/check_oracle_bar.sh,
// run by CI.
TEST(Sweep, PlannerKeepsArmsThatTheShortHorizonLoses) {
  for (const int index : {64, 96, 150, 173}) {
    SCOPED_TRACE("arm " + std::to_string(index));
    const auto [arm, task] = seed1_arm(index);
    RunOptions opt;
    opt.settings.planner.horizon = 0.0;
    const RunResult off = run_closed_loop(arm.model, task, opt);
    EXPECT_FALSE(off.summary.completed);
    opt.settings.planner.horizon = ControllerSettings{}.planner.horizon;
    const RunResult on = run_closed_loop(arm.model, task, opt);
    EXPECT_TRUE(on.summary.completed) << "max error " << on.summary.position_error[3].max << " m";
    EXPECT_EQ(on.summary.violations.total(), 0);
    EXPECT_EQ(on.summary.fallbacks, 0);
  }
}

// Two terms of the planner's cost keep its plans off the limits: the
// limit-margin band (planner_margin_weight) and the acceleration weight
// (planner_acceleration_weight), which leaves the plan no free null-space
// motion. Seed-1 arm 181 with a 3 s planner is kept by the defaults and by
// either term alone. Without both (the band at 0, the oracle's
// acceleration weight 1e-8) the arm is on the edge: the GCC release build
// loses it at a joint limit, the Clang sanitizer build keeps it, so that
// run is only held to the limits here.
TEST(Sweep, PlannerBandOrAccelerationWeightKeepsThePlanOffTheLimits) {
  const auto [arm, task] = seed1_arm(181);
  RunOptions opt;
  opt.settings.planner.horizon = 3.0;
  const RunResult on = run_closed_loop(arm.model, task, opt);
  EXPECT_TRUE(on.summary.completed) << "max error " << on.summary.position_error[3].max << " m";
  EXPECT_EQ(on.summary.violations.total(), 0);
  RunOptions bare = opt;
  bare.settings.planner.margin_weight = 0.0;
  bare.settings.planner.acceleration_weight = 1e-8;
  const RunResult off = run_closed_loop(arm.model, task, bare);
  EXPECT_EQ(off.summary.violations.total(), 0);
  for (const bool band : {true, false}) {
    RunOptions one = bare;
    if (band)
      one.settings.planner.margin_weight = ControllerSettings{}.planner.margin_weight;
    else
      one.settings.planner.acceleration_weight = ControllerSettings{}.planner.acceleration_weight;
    const RunResult r = run_closed_loop(arm.model, task, one);
    EXPECT_TRUE(r.summary.completed) << (band ? "band only" : "acceleration weight only");
    EXPECT_EQ(r.summary.violations.total(), 0);
  }
}

// The acceleration weight also keeps the plan's null-space accelerations
// from zig-zagging between knots, which the pull passes to the arm: on
// seed-1 arm 0 with the default planner the spiral's rms jerk is under
// 1 rad/s^3 with it and over 4 with the oracle's weight 1e-8.
TEST(Sweep, PlannerAccelerationWeightKeepsTheSpiralSmooth) {
  const auto [arm, task] = seed1_arm(0);
  RunOptions opt;
  const RunResult with = run_closed_loop(arm.model, task, opt);
  EXPECT_TRUE(with.summary.completed);
  EXPECT_LT(diagnose_run(arm.model, with).rms_jerk, 1.0);
  opt.settings.planner.acceleration_weight = 1e-8;
  const RunResult without = run_closed_loop(arm.model, task, opt);
  EXPECT_GT(diagnose_run(arm.model, without).rms_jerk, 4.0);
}

TEST(RandomArm, BadOptionsAreRefused) {
  RandomArmOptions o;
  o.dof_min = 5;
  o.dof_max = 4;
  EXPECT_THROW(make_random_arm(1, 0, o, "x"), std::invalid_argument);
  o = {};
  o.home_range = 3.0;
  EXPECT_THROW(make_random_arm(1, 0, o, "x"), std::invalid_argument);
}

TEST(Sweep, SameSeedSameSummaryAndNoLimitViolations) {
  const fs::path d1 = fresh_dir("a"), d2 = fresh_dir("b"), d3 = fresh_dir("c");
  std::string text;
  const std::string args = "sweep --count 2 --dof-min 4 --dof-max 6 --seed 5 --out ";
  ASSERT_EQ(run(args + d1.string(), &text), 0) << text;
  ASSERT_EQ(run(args + d2.string(), &text), 0) << text;
  const auto j1 = read_json(d1 / "summary.json"), j2 = read_json(d2 / "summary.json");
  for (const char* key : {"count", "completed", "joint_limit_violations", "fallbacks", "arms"})
    EXPECT_TRUE(j1.contains(key)) << key;
  EXPECT_EQ(j1["count"], 2);
  ASSERT_EQ(j1["arms"].size(), 2u);
  EXPECT_EQ(j1["joint_limit_violations"], 0);
  int completed = 0;
  for (const auto& arm : j1["arms"]) {
    for (const char* key : {"modules", "dof", "completed", "errors"})
      EXPECT_TRUE(arm.contains(key)) << key;
    EXPECT_GE(arm["dof"].get<int>(), 4);
    EXPECT_LE(arm["dof"].get<int>(), 6);
    EXPECT_EQ(arm["joint_limit_violations"], 0);
    completed += arm["completed"].get<bool>();
  }
  EXPECT_EQ(j1["completed"], completed);
  EXPECT_EQ(deterministic(j1), deterministic(j2));
  EXPECT_TRUE(j1["indices"].is_null());
  // --arms re-runs chosen arms of the same seed: the same arm, the same result.
  const fs::path d4 = fresh_dir("arms");
  ASSERT_EQ(run("sweep --arms 1 --dof-min 4 --dof-max 6 --seed 5 --out " + d4.string(), &text), 0)
      << text;
  const auto j4 = read_json(d4 / "summary.json");
  EXPECT_EQ(j4["count"], 1);
  EXPECT_EQ(j4["indices"], nlohmann::json::array({1}));
  ASSERT_EQ(j4["arms"].size(), 1u);
  EXPECT_EQ(j4["arms"][0], j1["arms"][1]);
  // The refusals of --arms are docs/errors.md F47-F49 (test_bad_input).
  // Another seed gives other arms.
  ASSERT_EQ(run("sweep --count 2 --dof-min 4 --dof-max 6 --seed 6 --out " + d3.string(), &text), 0)
      << text;
  EXPECT_NE(read_json(d3 / "summary.json")["arms"], j1["arms"]);
}

TEST(Sweep, ShortSoakRunKeepsMemoryFlatAndTheLimits) {
  const fs::path d = fresh_dir("long");
  std::string text;
  ASSERT_EQ(run("sweep --long 10000 --robot robots/B.yaml --out " + d.string(), &text), 0) << text;
  const auto j = read_json(d / "long.json");
  EXPECT_EQ(j["steps"], 10000);
  EXPECT_EQ(j["joint_limit_violations"], 0);
  EXPECT_EQ(j["fallbacks"], 0);
  EXPECT_EQ(j["rejected"], 0);
  // Tracking is as good at the end as at the start (the task repeats).
  EXPECT_LT(j["position_error_max_m"].get<double>(), 0.01);
  const auto blocks = j["rss_kib"]["blocks"].get<std::vector<double>>();
  ASSERT_EQ(blocks.size(), 10u);
  // After the first fifth (warm-up: caches, allocator pools), RSS stays flat:
  // a leak of one small block per step would add several MB here. ASan's
  // quarantine holds freed memory, so its RSS grows by design: skipped there.
  if (!built_with_asan()) {
    EXPECT_LT(j["rss_kib"]["end"].get<double>() - blocks[1], 1024.0) << text;
  }
}
