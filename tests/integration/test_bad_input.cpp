// Bad input, all of it, through the CLI binary: every file it reads (robot
// YAML, URDF, task YAML, settings YAML) and every flag. Each case must exit
// with status 2, print one message naming the file, the field and (YAML) the
// line, and leave no output behind. docs/errors.md lists the same cases by id.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/run_cli.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
  int status = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

Result run(const std::string& args) {
  const fs::path o = hmpc::testing::temp_path("bad_input_stdout.txt");
  const fs::path e = hmpc::testing::temp_path("bad_input_stderr.txt");
  const std::string cmd =
      std::string(HMPC_CLI) + " " + args + " > " + o.string() + " 2> " + e.string();
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(o), slurp(e)};
}

int lines_of(const std::string& s) {
  int n = 0;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) n += !l.empty();
  return n;
}

struct Case {
  std::string id;        ///< row of docs/errors.md
  std::string args;      ///< after `hmpc`; " --out DIR" is appended when `out`
  std::string expect;    ///< substring of stderr: "FILE:LINE: FIELD: message..." or the flag
  bool out = true;       ///< the subcommand takes --out: check nothing is written
  bool one_line = true;  ///< stderr is exactly one "hmpc: error: ..." line
};

const std::string kR = "--robot robots/B.yaml ";
const std::string kBad = "tests/data/bad/";
const std::string kRob = "tests/data/robot/";
const std::string kTask = "tests/data/task/";

std::vector<Case> cases() {
  std::vector<Case> c = {
      // --- robot YAML -------------------------------------------------------
      {"R1", "run --robot robots/nope.yaml", "robots/nope.yaml: cannot read robot file"},
      {"R2", "run --robot tests/data/bad", "tests/data/bad: cannot read robot file"},
      {"R3", "run --robot " + kBad + "robot_empty.yaml", kBad + "robot_empty.yaml: expected a map"},
      {"R4", "run --robot " + kRob + "malformed.yaml", kRob + "malformed.yaml:3: malformed YAML"},
      {"R5", "run --robot " + kBad + "robot_not_map.yaml",
       kBad + "robot_not_map.yaml:1: expected a map"},
      {"R6", "run --robot " + kRob + "unknown_key.yaml",
       kRob + "unknown_key.yaml:4: limts: unknown key (did you mean 'limits'?)"},
      {"R7", "run --robot " + kBad + "robot_limits_unknown.yaml",
       kBad +
           "robot_limits_unknown.yaml:4: limits.positon: unknown key (did you mean 'position'?)"},
      {"R8", "run --robot " + kRob + "unknown_module.yaml",
       kRob + "unknown_module.yaml:4: modules[1]: unknown module 'elbw' (did you mean 'elbow'?)"},
      {"R9", "run --robot " + kRob + "unknown_module_key.yaml",
       kRob + "unknown_module_key.yaml:4: modules[1].lenght: unknown key (did you mean 'length'?)"},
      {"R10", "run --robot " + kRob + "duplicate_key.yaml",
       kRob + "duplicate_key.yaml:4: home: duplicate key"},
      {"R11", "run --robot " + kBad + "robot_home_word.yaml",
       kBad + "robot_home_word.yaml:3: home: expected a list of joint angles (rad), or auto"},
      {"R12", "run --robot " + kBad + "robot_home_type.yaml",
       kBad + "robot_home_type.yaml:3: home[1]: expected a number, got 'abc'"},
      {"R13", "run --robot " + kRob + "home_length.yaml",
       kRob + "home_length.yaml:3: home: has 2 values, the arm has 3 active modules"},
      {"R14", "run --robot " + kRob + "home_outside.yaml",
       kRob + "home_outside.yaml:3: home[1]: 3 rad is outside the limits"},
      {"R15", "run --robot " + kBad + "robot_modules_not_list.yaml",
       kBad + "robot_modules_not_list.yaml:2: modules: expected a list of modules"},
      {"R16", "run --robot " + kBad + "robot_no_active.yaml",
       kBad + "robot_no_active.yaml:2: modules: no active module"},
      {"R17", "run --robot " + kRob + "link_no_length.yaml",
       kRob + "link_no_length.yaml:2: modules[1]: link needs a length"},
      {"R18", "run --robot " + kBad + "robot_negative_link.yaml",
       kBad + "robot_negative_link.yaml:2: modules[1].link: must be > 0, got -0.3"},
      {"R19", "run --robot " + kBad + "robot_twist_nan.yaml",
       kBad + "robot_twist_nan.yaml:2: modules[1].twist: must be finite"},
      {"R20", "run --robot " + kRob + "limits_nan.yaml",
       kRob + "limits_nan.yaml:4: limits.velocity: must be finite"},
      {"R21", "run --robot " + kRob + "limits_inf.yaml",
       kRob + "limits_inf.yaml:4: limits.position: must be finite"},
      {"R22", "run --robot " + kRob + "limits_zero.yaml",
       kRob + "limits_zero.yaml:4: limits.position: must be > 0, got 0"},
      {"R23", "run --robot " + kRob + "limits_inverted.yaml",
       kRob + "limits_inverted.yaml:7: limits.acceleration: must be > 0, got -0.5"},
      {"R24", "run --robot " + kBad + "robot_velocity_negative.yaml",
       kBad + "robot_velocity_negative.yaml:4: limits.velocity: must be > 0, got -2.0"},
      {"R25", "run --robot " + kRob + "both_forms.yaml",
       kRob + "both_forms.yaml:1: modules: give either urdf: or modules:, not both"},
      {"R26", "run --robot " + kBad + "robot_lock_modules.yaml",
       kBad + "robot_lock_modules.yaml:3: lock: unknown key"},
      // --- URDF (form (a)) --------------------------------------------------
      {"U1", "run --robot " + kRob + "urdf_missing.yaml",
       kRob + "urdf_missing.yaml:2: urdf: URDF file not found"},
      {"U2", "run --robot " + kBad + "robot_urdf_dir.yaml",
       kBad + "robot_urdf_dir.yaml:2: urdf: URDF file not found"},
      {"U3", "run --robot " + kBad + "robot_urdf_empty.yaml",
       kBad + "robot_urdf_empty.yaml:2: urdf: cannot read URDF"},
      // urdfdom's own diagnostic (with the URDF's line) in the one line.
      {"U4", "run --robot " + kRob + "urdf_malformed.yaml",
       kRob + "urdf_malformed.yaml:2: urdf: malformed URDF: " + kRob +
           "broken.urdf (Error=XML_ERROR_MISMATCHED_ELEMENT ErrorID=14 (0xe) Line number=4"},
      {"U5", "run --robot " + kRob + "urdf_no_ee.yaml",
       kRob + "urdf_no_ee.yaml:3: ee_frame: no frame 'tool9'"},
      {"U6", "run --robot " + kRob + "home_length_urdf.yaml",
       kRob + "home_length_urdf.yaml:4: home: has 3 values, the robot has 6 joints"},
      {"U9", "run --robot " + kBad + "robot_lock_unknown.yaml",
       kBad + "robot_lock_unknown.yaml:4: lock.elbow: no joint 'elbow' in "},
      {"U10", "run --robot " + kBad + "robot_lock_outside.yaml",
       kBad + "robot_lock_outside.yaml:4: lock.elbow_joint: 4 is outside the URDF's range "
              "[-3.14159, 3.14159] of 'elbow_joint'"},
      {"U11", "run --robot " + kBad + "robot_lock_list.yaml",
       kBad + "robot_lock_list.yaml:4: lock: expected a map {joint: value (rad or m)}"},
      {"U7", "run --robot " + kBad + "robot_urdf_inverted_limits.yaml",
       kBad +
           "robot_urdf_inverted_limits.yaml:2: urdf: joint 'j1': lower limit 1 > upper limit -1"},
      // --- task YAML ----------------------------------------------------------
      {"T1", "run " + kR + "--task tasks/nope.yaml", "tasks/nope.yaml: file: does not exist"},
      {"T2", "run " + kR + "--task tests/data/bad", "tests/data/bad: file: is a directory"},
      {"T3", "run " + kR + "--task " + kTask + "empty.yaml",
       kTask + "empty.yaml:1: yaml: empty file"},
      {"T4", "run " + kR + "--task " + kTask + "malformed.yaml",
       kTask + "malformed.yaml:4: yaml: malformed YAML"},
      {"T5", "run " + kR + "--task " + kTask + "not_a_map.yaml",
       kTask + "not_a_map.yaml:1: yaml: expected a task mapping"},
      {"T6", "run " + kR + "--task " + kTask + "unknown_key.yaml",
       kTask + "unknown_key.yaml:2: max_velocty: unknown key (did you mean 'max_velocity'?)"},
      {"T7", "run " + kR + "--task " + kBad + "task_unknown_top_key.yaml",
       kBad + "task_unknown_top_key.yaml:2: prioritys: unknown key (did you mean 'priorities'?)"},
      {"T8", "run " + kR + "--task " + kBad + "task_unknown_spiral_key.yaml",
       kBad + "task_unknown_spiral_key.yaml:3: spiral.pich: unknown key (did you mean 'pitch'?)"},
      {"T9", "run " + kR + "--task " + kTask + "duplicate_key.yaml",
       kTask + "duplicate_key.yaml:3: max_velocity: duplicate key"},
      {"T10", "run " + kR + "--task " + kTask + "missing_max_velocity.yaml",
       kTask + "missing_max_velocity.yaml:1: max_velocity: missing required key"},
      {"T11", "run " + kR + "--task " + kTask + "missing_spiral_radius.yaml",
       kTask + "missing_spiral_radius.yaml:1: spiral.radius: missing required key"},
      {"T12", "run " + kR + "--task " + kBad + "task_radius_type.yaml",
       kBad + "task_radius_type.yaml:3: spiral.radius: expected a number, got 'abc'"},
      {"T13", "run " + kR + "--task " + kBad + "task_waypoint_type.yaml",
       kBad + "task_waypoint_type.yaml:5: waypoints[1].position[1]: expected a number, got 'zero'"},
      {"T14", "run " + kR + "--task " + kTask + "nonfinite_position.yaml",
       kTask + "nonfinite_position.yaml:5: waypoints[1].position[1]: must be finite"},
      {"T15", "run " + kR + "--task " + kBad + "task_turns_inf.yaml",
       kBad + "task_turns_inf.yaml:1: spiral.turns: must be finite"},
      {"T16", "run " + kR + "--task " + kTask + "overflow_spiral.yaml",
       kTask + "overflow_spiral.yaml:1: spiral.radius: must be in (0, 10] m, got 1e+300"},
      {"T17", "run " + kR + "--task " + kBad + "task_zero_duration.yaml",
       kBad + "task_zero_duration.yaml:3: spiral.duration: must be in [0.001, 1e+06] s, got 0"},
      {"T18", "run " + kR + "--task " + kBad + "task_negative_duration.yaml",
       kBad +
           "task_negative_duration.yaml:3: spiral.duration: must be in [0.001, 1e+06] s, got -5"},
      {"T19", "run " + kR + "--task " + kTask + "negative_radius.yaml",
       kTask + "negative_radius.yaml:1: spiral.radius: must be in (0, 10] m, got -0.08"},
      {"T20", "run " + kR + "--task " + kBad + "task_zero_axis.yaml",
       kBad + "task_zero_axis.yaml:2: spiral.axis: must not be the zero vector"},
      {"T21", "run " + kR + "--task " + kBad + "task_zero_velocity.yaml",
       kBad + "task_zero_velocity.yaml:1: max_velocity: must be in [0.0001, 10] m/s, got 0"},
      {"T22", "run " + kR + "--task " + kTask + "empty_waypoints.yaml",
       kTask + "empty_waypoints.yaml:3: waypoints: is empty"},
      {"T23", "run " + kR + "--task " + kTask + "one_waypoint.yaml",
       kTask + "one_waypoint.yaml:4: waypoints: needs at least 2 waypoints, got 1"},
      {"T24", "run " + kR + "--task " + kTask + "duplicate_waypoints.yaml",
       kTask + "duplicate_waypoints.yaml:6: waypoints[2]: same position and orientation"},
      {"T25", "run " + kR + "--task " + kTask + "bad_frame.yaml",
       kTask + "bad_frame.yaml:1: frame: expected 'start' or 'world', got 'strat' (did you mean "
               "'start'?)"},
      {"T26", "run " + kR + "--task " + kBad + "task_bad_direction.yaml",
       kBad + "task_bad_direction.yaml:1: priorities.high: unknown direction 'q'"},
      {"T27", "run " + kR + "--task " + kTask + "empty_high.yaml",
       kTask + "empty_high.yaml:1: priorities.high: must list at least one direction"},
      // --- settings YAML ------------------------------------------------------
      {"S1", "run " + kR + "--settings " + kBad + "nope.yaml",
       kBad + "nope.yaml: cannot open file for reading"},
      {"S2", "run " + kR + "--settings " + kBad + "settings_empty.yaml",
       kBad + "settings_empty.yaml: empty document"},
      {"S3", "run " + kR + "--settings " + kBad + "settings_malformed.yaml",
       kBad + "settings_malformed.yaml:2: malformed YAML"},
      {"S4", "run " + kR + "--settings " + kBad + "settings_not_map.yaml",
       kBad + "settings_not_map.yaml:1: expected a mapping of setting: value"},
      {"S5", "run " + kR + "--settings " + kBad + "settings_unknown.yaml",
       kBad + "settings_unknown.yaml:1: N_hh: unknown setting (did you mean 'N_h'?)"},
      {"S6", "run " + kR + "--settings " + kBad + "settings_type.yaml",
       kBad + "settings_type.yaml:1: N_h: expected an integer"},
      {"S7", "run " + kR + "--settings " + kBad + "settings_bool.yaml",
       kBad + "settings_bool.yaml:1: low_level_keeps_high_cost: expected true or false"},
      {"S8", "run " + kR + "--settings " + kBad + "settings_mode.yaml",
       kBad + "settings_mode.yaml:1: priority_mode: expected 'inequality' or 'equality'"},
      {"S9", "run " + kR + "--settings " + kBad + "settings_nan.yaml",
       kBad + "settings_nan.yaml:1: position_tolerance: expected a finite number"},
      {"S10", "run " + kR + "--settings " + kBad + "settings_negative_dt.yaml",
       kBad + "settings_negative_dt.yaml:1: dt: must be in [0.0001, 1] s, got -0.01"},
      {"S11", "run " + kR + "--settings " + kBad + "settings_zero_horizon.yaml",
       kBad + "settings_zero_horizon.yaml:2: N_h: must be in [1, 200], got 0"},
      {"S12", "run " + kR + "--settings " + kBad + "settings_huge_horizon.yaml",
       kBad + "settings_huge_horizon.yaml:1: N_h: must be in [1, 200], got 100000"},
      {"S13", "run " + kR + "--settings " + kBad + "settings_nl_gt_nh.yaml",
       kBad + "settings_nl_gt_nh.yaml:2: N_l: must be in [1, N_h]: the low level is linearised "
              "along the high level's prediction; got N_l 10 > N_h 5"},
      {"S14", "run " + kR + "--settings " + kBad + "settings_iterations.yaml",
       kBad + "settings_iterations.yaml:1: qp_max_iterations: must be in [1, 1e+06], got -3"},
      {"S15", "run " + kR + "--settings " + kBad + "settings_duplicate.yaml",
       kBad + "settings_duplicate.yaml:2: dt: duplicate key"},
      {"S16", "run " + kR + "--settings " + kBad + "settings_key_not_scalar.yaml",
       kBad + "settings_key_not_scalar.yaml:1: expected a setting name"},
      {"S17", "run " + kR + "--settings " + kBad + "settings_tiny_dt.yaml",
       kBad + "settings_tiny_dt.yaml:1: dt: must be in [0.0001, 1] s, got 1e-09"},
      {"S18", "run " + kR + "--settings " + kBad + "settings_replaced_key.yaml",
       kBad + "settings_replaced_key.yaml:1: refine_priority: replaced by hierarchy_mode"},
      {"S19", "run " + kR + "--settings " + kBad + "settings_preset_contradiction.yaml",
       kBad + "settings_preset_contradiction.yaml:2: error_saturation: contradicts preset paper, "
              "which forces it to 0 (the paper's cost (eq. 5-7) has no error saturation); drop the "
              "preset or the override"},
      {"S20", "run " + kR + "--settings " + kBad + "settings_hierarchy_mode.yaml",
       kBad + "settings_hierarchy_mode.yaml:1: hierarchy_mode: expected 'shifted_plan'"},
      {"S21", "run " + kR + "--preset default --settings tests/data/settings_paper.yaml",
       "tests/data/settings_paper.yaml: preset: the file's preset 'paper' contradicts --preset "
       "default"},
      {"S22", "run " + kR + "--preset Paper", "hmpc: --preset: expected 'default' or 'paper'"},
      {"S23", "run " + kR + "--settings " + kBad + "settings_lookahead.yaml",
       kBad + "settings_lookahead.yaml:1: limit_margin_lookahead: must be in [0, 10] braking "
              "times, got 11"},
      {"S24", "run " + kR + "--settings " + kBad + "settings_velocity_limit_weight.yaml",
       kBad + "settings_velocity_limit_weight.yaml:1: regularisation_velocity_limit_weight: must "
              "be in [0, 1e+06], got -1"},
      {"S25", "run " + kR + "--settings " + kBad + "settings_planner_horizon.yaml",
       kBad + "settings_planner_horizon.yaml:1: planner_horizon: must be in [0, 60] s, got 61"},
      {"S26", "run " + kR + "--settings " + kBad + "settings_planner_dt.yaml",
       kBad + "settings_planner_dt.yaml:2: planner_dt: must be in [dt, 1] s, got 0.001 < dt 0.01"},
      {"S27", "run " + kR + "--settings " + kBad + "settings_planner_knots.yaml",
       kBad + "settings_planner_knots.yaml:1: planner_horizon: must span 2 to 1000 knots of "
              "planner_dt (or be 0 = off), got 0.05 s of 0.1 s knots"},
      {"S28", "run " + kR + "--settings " + kBad + "settings_planner_period.yaml",
       kBad + "settings_planner_period.yaml:2: planner_period: must be in [dt, planner_horizon] s, "
              "got 4"},
      {"S29", "run " + kR + "--settings " + kBad + "settings_planner_iterations.yaml",
       kBad + "settings_planner_iterations.yaml:1: planner_iterations: must be in [1, 100], got 0"},
      {"S30", "run " + kR + "--settings " + kBad + "settings_planner_weight.yaml",
       kBad + "settings_planner_weight.yaml:1: planner_weight: must be in [0, 1e+06], got -1"},
      {"S31", "run " + kR + "--settings " + kBad + "settings_planner_secondary_weight.yaml",
       kBad + "settings_planner_secondary_weight.yaml:1: planner_secondary_weight: must be in [0, "
              "1], got 2"},
      {"S32", "run " + kR + "--settings " + kBad + "settings_planner_margin_weight.yaml",
       kBad + "settings_planner_margin_weight.yaml:1: planner_margin_weight: must be in [0, "
              "1e+06], got -1"},
      {"S33", "run " + kR + "--settings " + kBad + "settings_planner_acceleration_weight.yaml",
       kBad + "settings_planner_acceleration_weight.yaml:1: planner_acceleration_weight: must be "
              "in [1e-09, 1e+06], got 0"},
      {"S34", "run " + kR + "--settings " + kBad + "settings_step_budget.yaml",
       kBad + "settings_step_budget.yaml:2: step_budget: must be in [0, 1] periods, got 1.5"},
      {"S35", "run " + kR + "--settings " + kBad + "settings_planner_mode.yaml",
       kBad + "settings_planner_mode.yaml:1: planner_mode: expected 'in_step' or 'sliced'"},
      {"S36", "run " + kR + "--settings " + kBad + "settings_planner_start.yaml",
       kBad + "settings_planner_start.yaml:2: planner_start: expected 'state' or 'prediction'"},
      {"S37", "run " + kR + "--settings " + kBad + "settings_planner_slice_work.yaml",
       kBad +
           "settings_planner_slice_work.yaml:1: planner_slice_work: must be in [1, 1000], got 0"},
      // --- flags ----------------------------------------------------------------
      // CLI11's own parse errors: the flag and a hint line.
      {"F1", "run", "--robot is required", true, false},
      {"F2", "run --robot", "--robot: 1 required TEXT missing", false, false},
      {"F3", "frobnicate", "A subcommand is required", false, false},
      {"F4", "run " + kR + "--robt x", "not expected: x --robt", true, false},
      {"F5", "run " + kR + "--noise-v abc", "Could not convert: --noise-v = abc", true, false},
      {"F6", "run " + kR + "--seed -1", "Could not convert: --seed = -1", true, false},
      {"F7", "run " + kR + "--controller pid", "unknown controller 'pid'"},
      {"F8", "run " + kR + "--noise-q -1", "hmpc run: --noise-q: must be in [0, 1] rad, got -1"},
      {"F9", "run " + kR + "--noise-q nan", "hmpc run: --noise-q: must be in [0, 1] rad, got nan"},
      {"F28", "run " + kR + "--plant bullet",
       "hmpc run: --plant: expected kinematic or mujoco, got 'bullet'"},
      {"F29", "run " + kR + "--model-error 0.2",
       "hmpc run: --model-error: the kinematic plant has no masses to get wrong; add --plant "
       "mujoco"},
      {"F30", "run " + kR + "--plant mujoco --payload -1",
       "hmpc run: --payload: must be in [0, 100] kg, got -1"},
      {"F31", "run " + kR + "--plant mujoco --model-error 2",
       "hmpc run: --model-error: must be in [0, 0.9], got 2"},
      {"F33", "run " + kR + "--noise-q 0.9",
       "position_noise: the position margin of 4.05 rad leaves joint 0 less than a tenth of its "
       "range of 5.5 rad"},
      {"F34", "run " + kR + "--noise-v 9",
       "velocity_noise: the velocity margin of 40.5 rad/s leaves joint 0 less than a tenth of its "
       "limit of 2 rad/s"},
      {"F35", "sweep --count 1 --symmetric-limits --noise-q 0.9",
       "position_noise: the position margin of 4.05 rad leaves joint 0 less than a tenth of its "
       "range of 5.5 rad"},
      {"F36", "sweep --long 1000 --noise-v 9",
       "velocity_noise: the velocity margin of 40.5 rad/s leaves joint 0 less than a tenth of its "
       "limit of 2 rad/s"},
      {"F37", "tune --controller hqp --budget -1",
       "hmpc tune: --budget: must be in [0, 100000], got -1"},
      {"F38", "tune --controller hqp --threads 0",
       "hmpc tune: --threads: must be in [1, 256], got 0"},
      {"F39", "tune --controller hqp --secondary-slack nan",
       "hmpc tune: --secondary-slack: must be in [0, 10], got nan"},
      {"F40", "tune --controller hqp --holdout-random 5000",
       "hmpc tune: --holdout-random: must be in [0, 1000], got 5000"},
      {"F41", "tune --controller hqp --tasks tests/data/task/orientation_high.yaml",
       "tests/data/task/orientation_high.yaml: priorities: hmpc tune scores the position as the "
       "high priority"},
      {"F42", "compare --tuned /nonexistent/dir",
       "hmpc compare: --tuned: no /nonexistent/dir/hmpc.yaml for controller hmpc"},
      {"F43", "run " + kR + "--controller oracle --plant mujoco",
       "controller: the oracle plans on the kinematic plant without delay, noise, model error or "
       "payload"},
      {"F44", "sweep --count 1 --oracle --delay",
       "hmpc sweep: --oracle: controller: the oracle plans on the kinematic plant"},
      {"F45", "tune --controller oracle",
       "hmpc tune: --controller: the oracle has no settings to tune"},
      {"F46",
       "run --robot robots/ur5.yaml --task tests/data/task/very_long.yaml --controller oracle",
       "oracle: planning 937501 steps of a 6-joint arm needs about"},
      {"F47", "sweep --arms 1,100000",
       "hmpc sweep: --arms: every index must be between 0 and 99999, got '100000'"},
      {"F47", "sweep --arms \"\"",
       "hmpc sweep: --arms: every index must be between 0 and 99999, got ''"},
      {"F47", "sweep --arms abc",
       "hmpc sweep: --arms: every index must be between 0 and 99999, got 'abc'"},
      {"F47", "sweep --arms 1,,2",
       "hmpc sweep: --arms: every index must be between 0 and 99999, got ''"},
      {"F47", "sweep --arms 1,",
       "hmpc sweep: --arms: every index must be between 0 and 99999, got ''"},
      {"F48", "sweep --arms 3,3", "hmpc sweep: --arms: index 3 is given twice"},
      {"F49", "sweep --arms 1 --count 2", "--count excludes --arms", true, false},
      // An explicit empty preset is refused, not read as "no preset".
      {"F50", "run " + kR + "--preset \"\"", "--preset: expected 'default' or 'paper', got ''",
       true, false},
      {"F50", "compare --preset \"\"", "--preset: expected 'default' or 'paper', got ''", true,
       false},
      {"F51",
       "tune --controller hqp --cases tests/data/cases/bad_speed.yaml --robots robots/E.yaml",
       "--robots excludes --cases", true, false},
      {"F52", "tune --controller hqp --cases tests/data/cases/bad_speed.yaml",
       "tests/data/cases/bad_speed.yaml:3: training[0].speed: must be in (0, 100], got 0"},
      {"F53", "tune --controller hqp --cases tests/data/cases/missing_robot.yaml",
       "tests/data/cases/nope.yaml: cannot read robot file"},
      {"F54", "tune --controller hqp --servo module",
       "hmpc tune: --servo: the kinematic plant has no joint servo; add --plant mujoco"},
      {"F32", "compare --payload 1",
       "hmpc compare: --payload: the kinematic plant has no dynamics to carry it; add --plant "
       "mujoco"},
      {"F10", "compare --controllers foo", "unknown controller 'foo'"},
      {"F11", "compare --robots " + kRob + "unknown_key.yaml",
       kRob + "unknown_key.yaml:4: limts: unknown key"},
      {"F12", "urdf " + kRob + "unknown_module.yaml",
       kRob + "unknown_module.yaml:4: modules[1]: unknown module 'elbw'", false},
      {"F13", "urdf", "robot is required", false, false},
      {"F14", "sweep", "hmpc sweep: --count: required (or --arms, or --long STEPS)"},
      {"F15", "sweep --count -3", "hmpc sweep: --count: must be between 1 and 100000, got -3"},
      {"F16", "sweep --count abc", "Could not convert: --count = abc", true, false},
      {"F17", "sweep --count 2 --dof-min 0", "hmpc sweep: --dof-min: must be between 3 and 12"},
      {"F18", "sweep --count 2 --dof-min 5 --dof-max 4",
       "hmpc sweep: --dof-max: must be between --dof-min (5) and 12, got 4"},
      {"F19", "sweep --count 2 --seed -4", "--seed", true, false},
      {"F20", "sweep --count 2 --task " + kTask + "malformed.yaml",
       kTask + "malformed.yaml:4: yaml: malformed YAML"},
      {"F21", "sweep --count 2 --settings " + kBad + "settings_unknown.yaml",
       kBad + "settings_unknown.yaml:1: N_hh: unknown setting"},
      {"F22", "sweep --long 5", "hmpc sweep: --long: must be between 1000 and 1e8 steps, got 5"},
      {"F23", "sweep --long 10000 --robot " + kRob + "unknown_key.yaml",
       kRob + "unknown_key.yaml:4: limts: unknown key"},
      {"F24", "run " + kR + "--qp-backend qpoases3", "unknown QP backend 'qpoases3'"},
      {"F25", "compare --qp-backend osqp", "unknown QP backend 'osqp'"},
      {"F26", "sweep --count 2 --qp-backend x", "unknown QP backend 'x'"},
      {"F27", "bench --qp-backend x", "unknown QP backend 'x'", false},
  };
  return c;
}

}  // namespace

TEST(BadInput, EveryCaseExitsTwoWithOneMessageNamingFileFieldLineAndWritesNothing) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.id + ": hmpc " + c.args);
    const fs::path out = hmpc::testing::temp_path("bad_input_out_" + c.id);
    fs::remove_all(out);
    const Result r = run(c.args + (c.out ? " --out " + out.string() : ""));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << "expected: " << c.expect << "\n" << r.err;
    if (c.one_line) {
      EXPECT_EQ(lines_of(r.err), 1) << r.err;
      EXPECT_EQ(r.err.rfind("hmpc: error: ", 0), 0u) << r.err;
    }
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    // No partial output: the directory is not even created.
    EXPECT_FALSE(fs::exists(out)) << "left " << out;
  }
}

TEST(BadInput, UnwritableOutputDirectoryIsRefusedBeforeAnyRun) {
  // Root may write anywhere a mode allows: use paths no one can create.
  const std::vector<std::string> commands = {"run " + kR, "compare ", "robots ", "sweep --count 1 ",
                                             "sweep --long 1000 "};
  const std::vector<std::string> dirs = {"/proc/hmpc_out", kBad + "empty.urdf/out"};
  for (const std::string& cmd : commands) {
    for (const std::string& dir : dirs) {
      SCOPED_TRACE(cmd + dir);
      const Result r = run(cmd + "--out " + dir);
      EXPECT_EQ(r.status, 2) << r.err;
      EXPECT_NE(r.err.find(dir + ": --out: output directory cannot be written"), std::string::npos)
          << r.err;
      // Refused before the first run: nothing was simulated or printed.
      EXPECT_EQ(r.out.find("completed="), std::string::npos) << r.out;
    }
  }
}

TEST(BadInput, EveryFixtureUnderTestsDataBadIsUsed) {
  std::string all;
  for (const Case& c : cases()) all += c.args + " ";
  for (const auto& e : fs::directory_iterator(kBad)) {
    const std::string name = e.path().filename().string();
    if (name == "empty.urdf" || name == "bad_limits.urdf") continue;  // used through a robot YAML
    EXPECT_NE(all.find(name), std::string::npos) << name << " has no case";
  }
}
