// Settings presets and the hierarchy mode: the paper preset is Algorithm 1
// (every field it forces is checked, every contradiction refused), the
// settings file and the CLI apply it as documented, and the paper preset
// runs the spiral on the paper's morphologies A-E for every controller,
// with equality priority.
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <string>

#include "hmpc/common.hpp"
#include "hmpc/control/controller.hpp"
#include "hmpc/control/settings.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/settings_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "support/run_cli.hpp"

using namespace hmpc;

namespace {

/// For each field the paper preset forces: a change that contradicts it.
const std::map<std::string, std::function<void(ControllerSettings&)>>& contradictions() {
  static const std::map<std::string, std::function<void(ControllerSettings&)>> m = {
      {"hierarchy_mode", [](ControllerSettings& s) { s.hierarchy.mode = HierarchyMode::Refined; }},
      {"priority_mode",
       [](ControllerSettings& s) { s.hierarchy.priority = PriorityMode::Inequality; }},
      {"error_saturation", [](ControllerSettings& s) { s.task.error_saturation = 3.0; }},
      {"regularisation_jerk_time",
       [](ControllerSettings& s) { s.regularisation.jerk_time = 1e-3; }},
      {"low_level_keeps_high_cost",
       [](ControllerSettings& s) { s.hierarchy.low_level_keeps_high_cost = true; }},
      {"terminal_weight", [](ControllerSettings& s) { s.task.terminal_weight = 2.0; }},
      {"limit_margin_fraction", [](ControllerSettings& s) { s.limit_margin.fraction = 0.1; }},
      {"regularisation_velocity_feedforward",
       [](ControllerSettings& s) { s.regularisation.velocity_feedforward = true; }},
      {"planner_horizon", [](ControllerSettings& s) { s.planner.horizon = 3.0; }},
  };
  return m;
}

std::string refusal(const ControllerSettings& s) {
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

InputError parse_error(const std::string& yaml) {
  try {
    parse_controller_settings(yaml, "s.yaml");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << yaml;
  return InputError("", "", "");
}

}  // namespace

TEST(Presets, EveryForcedFieldHasAContradictionTest) {
  std::set<std::string> listed;
  for (const PresetField& f : paper_preset_fields()) listed.insert(f.name);
  std::set<std::string> tested;
  for (const auto& [name, _] : contradictions()) tested.insert(name);
  EXPECT_EQ(listed, tested);
}

TEST(Presets, ThePresetsValidateAndTheDefaultIsTheDefaults) {
  EXPECT_EQ(refusal(preset_settings(Preset::Paper)), "");
  EXPECT_EQ(refusal(preset_settings(Preset::Default)), "");
  const ControllerSettings d = preset_settings(Preset::Default), plain;
  EXPECT_EQ(d.hierarchy.mode, plain.hierarchy.mode);
  EXPECT_EQ(d.hierarchy.priority, plain.hierarchy.priority);
  EXPECT_EQ(d.task.error_saturation, plain.task.error_saturation);
  EXPECT_EQ(d.regularisation.jerk_time, plain.regularisation.jerk_time);
  const ControllerSettings p = preset_settings(Preset::Paper);
  EXPECT_EQ(p.preset, Preset::Paper);
  EXPECT_EQ(p.hierarchy.mode, HierarchyMode::Paper);
  EXPECT_EQ(p.hierarchy.priority, PriorityMode::Equality);
  EXPECT_EQ(p.task.error_saturation, 0.0);
  EXPECT_EQ(p.regularisation.jerk_time, 0.0);
  EXPECT_FALSE(p.hierarchy.low_level_keeps_high_cost);
  // What it does not force stays at the defaults.
  EXPECT_EQ(p.N_h, plain.N_h);
  EXPECT_EQ(p.regularisation.accel_fraction, plain.regularisation.accel_fraction);
}

// One refusal per contradictory combination, naming the field first.
TEST(Presets, ValidateRefusesEachFieldThatContradictsThePaperPreset) {
  for (const auto& [name, contradict] : contradictions()) {
    SCOPED_TRACE(name);
    ControllerSettings s = preset_settings(Preset::Paper);
    contradict(s);
    const std::string msg = refusal(s);
    EXPECT_EQ(msg.rfind(name + " contradicts preset paper", 0), 0u) << msg;
    // The same values without the paper label are a valid custom controller.
    s.preset = Preset::Default;
    EXPECT_EQ(refusal(s), "");
  }
}

TEST(Presets, AFilePresetAppliesWhereverItStands) {
  for (const std::string yaml : {"preset: paper\nN_h: 12\n", "N_h: 12\npreset: paper\n"}) {
    const ControllerSettings s = parse_controller_settings(yaml, "s.yaml");
    EXPECT_EQ(s.preset, Preset::Paper);
    EXPECT_EQ(s.hierarchy.mode, HierarchyMode::Paper);
    EXPECT_EQ(s.task.error_saturation, 0.0);
    EXPECT_EQ(s.N_h, 12);
  }
  // A preset replaces the base it is loaded onto.
  ControllerSettings base;
  base.N_l = 5;
  EXPECT_EQ(parse_controller_settings("preset: default\n", "s.yaml", base).N_l, 10);
}

TEST(Presets, AFileKeyThatContradictsItsPresetIsRefusedAtItsLine) {
  const InputError e = parse_error("preset: paper\nN_h: 12\nerror_saturation: 3\n");
  EXPECT_EQ(e.file(), "s.yaml");
  EXPECT_EQ(e.field(), "error_saturation");
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(e.message().find("contradicts preset paper"), std::string::npos) << e.message();
}

TEST(Presets, TheReplacedBooleansAreRefusedWithTheirReplacementNamed) {
  for (const std::string key : {"refine_priority", "plan_from_previous", "high_level_only"}) {
    SCOPED_TRACE(key);
    const InputError e = parse_error("N_h: 10\n" + key + ": false\n");
    EXPECT_EQ(e.field(), key);
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(e.message().find("replaced by hierarchy_mode"), std::string::npos) << e.message();
  }
}

TEST(Presets, UnknownPresetAndModeNamesAreRefused) {
  const InputError p = parse_error("preset: paperish\n");
  EXPECT_EQ(p.field(), "preset");
  EXPECT_EQ(p.line(), 1);
  EXPECT_NE(p.message().find("'default' or 'paper'"), std::string::npos) << p.message();
  const InputError h = parse_error("hierarchy_mode: shifted\n");
  EXPECT_EQ(h.field(), "hierarchy_mode");
  EXPECT_NE(h.message().find("'shifted_plan'"), std::string::npos) << h.message();
  EXPECT_THROW(hierarchy_mode_from_string(""), std::invalid_argument);
  EXPECT_THROW(preset_from_string("Paper"), std::invalid_argument);
}

TEST(Presets, MpcRefusesTheHighLevelOnlyMode) {
  const RobotModel model = load_robot("robots/D.yaml");
  ControllerSettings s;
  s.hierarchy.mode = HierarchyMode::HighLevelOnly;
  EXPECT_THROW(make_controller(ControllerKind::Mpc, model, s), std::invalid_argument);
  EXPECT_NO_THROW(make_controller(ControllerKind::Hqp, model, s));
}

TEST(Presets, TheCliRefusesAFileWhosePresetContradictsPreset) {
  std::string out, err;
  EXPECT_EQ(hmpc::testing::run_cli_argv({"run", "--robot", "robots/D.yaml", "--preset", "default",
                                         "--settings", "tests/data/settings_paper.yaml"},
                                        &out, &err, "presets"),
            2)
      << out << err;
  EXPECT_NE(err.find("settings_paper.yaml"), std::string::npos) << err;
  EXPECT_NE(err.find("contradicts --preset default"), std::string::npos) << err;
  EXPECT_EQ(hmpc::testing::run_cli_argv({"run", "--robot", "robots/D.yaml", "--preset", "papr"},
                                        &out, &err, "presets"),
            2)
      << out << err;
  EXPECT_NE(err.find("'default' or 'paper'"), std::string::npos) << err;
}

namespace {

const RunSummary& paper_run(const std::string& robot, ControllerKind kind,
                            HierarchyMode mode = HierarchyMode::Paper) {
  static std::map<std::string, RunSummary> cache;
  const std::string key = robot + to_string(kind) + to_string(mode);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  const RobotModel model = load_robot("robots/" + robot + ".yaml");
  RunOptions opt;
  opt.controller = kind;
  opt.settings = preset_settings(Preset::Paper);
  if (mode != HierarchyMode::Paper) {
    // The paper's fields with another mode: no longer the preset itself.
    opt.settings.preset = Preset::Default;
    opt.settings.hierarchy.mode = mode;
  }
  return cache[key] = run_closed_loop(model, load_task("tasks/spiral.yaml"), opt).summary;
}

class PaperPresetLoop : public ::testing::TestWithParam<std::tuple<std::string, ControllerKind>> {};

}  // namespace

// Algorithm 1 as written, with equality priority, on the paper's arms: the
// spiral runs inside every limit for every controller; hmpc completes it
// without a fallback.
TEST_P(PaperPresetLoop, TheSpiralRunsInsideEveryLimit) {
  const auto& [robot, kind] = GetParam();
  const RunSummary& s = paper_run(robot, kind);
  EXPECT_EQ(s.preset, "paper");
  EXPECT_EQ(s.priority_mode, "equality");
  EXPECT_TRUE(s.ran_to_end);
  EXPECT_EQ(s.violations.position, 0);
  EXPECT_EQ(s.violations.velocity, 0);
  EXPECT_EQ(s.violations.acceleration, 0);
  if (kind == ControllerKind::Hmpc) {
    EXPECT_TRUE(s.completed) << robot << ": max position error " << s.position_error[3].max;
    EXPECT_EQ(s.fallbacks, 0);
  }
}

// The equality rows keep what the high level achieved, as the low level's
// time-varying model evaluates it. In Algorithm 1 that target is the
// fixed-model answer, whose linearisation error the low level may keep: the
// closed loop's high-priority error is then up to about 2x its high level's
// alone, not the micrometre-for-
// micrometre equality the refinement gives. Allowed here: 2.5x + 1 um on the
// norm, 2.5x + 3 um on each axis, whose medians are a few um or less (a
// low level that left the high task unguarded would chase the secondary task
// at millimetres); the secondary task tracks better than the high level alone.
TEST_P(PaperPresetLoop, EqualityPriorityKeepsTheHighLevelsError) {
  const auto& [robot, kind] = GetParam();
  if (kind == ControllerKind::Mpc) GTEST_SKIP() << "mpc has a single level";
  const RunSummary& full = paper_run(robot, kind);
  const RunSummary& high = paper_run(robot, kind, HierarchyMode::HighLevelOnly);
  std::printf(
      "%s %s: position median %.2f um (high level alone %.2f um), orientation median "
      "%.3f deg (%.3f deg)\n",
      robot.c_str(), to_string(kind), 1e6 * full.position_error[3].median,
      1e6 * high.position_error[3].median, full.orientation_error[3].median * 57.29578,
      high.orientation_error[3].median * 57.29578);
  for (int i = 0; i < 4; ++i)
    EXPECT_LE(full.position_error[i].median,
              2.5 * high.position_error[i].median + (i == 3 ? 1e-6 : 3e-6))
        << "axis " << i;
  EXPECT_LT(full.orientation_error[3].median, high.orientation_error[3].median);
}

INSTANTIATE_TEST_SUITE_P(
    MorphologiesAtoE, PaperPresetLoop,
    ::testing::Combine(::testing::Values("A", "B", "C", "D", "E"),
                       ::testing::Values(ControllerKind::Hmpc, ControllerKind::Mpc,
                                         ControllerKind::Hqp)),
    [](const auto& p) { return std::get<0>(p.param) + "_" + to_string(std::get<1>(p.param)); });
