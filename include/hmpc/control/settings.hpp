#pragma once
/// \file settings.hpp
/// The one set of controller parameters shared by every robot (no
/// per-morphology tuning: the paper's central claim). Every weight is in
/// physical units and scaled by the arm's size where the physics demands
/// it; see docs/formulation.md for the cost each term enters.
#include <filesystem>
#include <string>
#include <vector>

namespace hmpc {

enum class ControllerKind {
  Hmpc,  ///< hierarchical MPC: high level (or the shifted plan), time-varying low level
  Mpc,   ///< weighted single-level MPC (Minniti et al.), model fixed over the horizon
  Hqp,   ///< hierarchical QP: the two levels with horizon 1
};
const char* to_string(ControllerKind k);
/// "hmpc" | "mpc" | "hqp"; throws std::invalid_argument otherwise ("oracle"
/// too: the offline bound is an evaluation, RunOptions::replay_oracle).
ControllerKind controller_kind_from_string(const std::string& s);

/// How the low level keeps what the high level achieved (paper's eq. for the
/// low-level MPC, whose right-hand side is incomplete; docs/formulation.md).
enum class PriorityMode {
  /// |e_H,k,i| <= |e*_H,k,i| + tol for every step k and high direction i;
  /// the room beyond e* only outside the stated measurement noise's band
  /// (ArmInterfaceSettings::position_noise; docs/formulation.md, section 5).
  Inequality,
  /// e_H,k,i = e*_H,k,i: the high level's predicted task rows are kept exactly.
  Equality,
};
/// "inequality" | "equality"; throws std::invalid_argument otherwise.
PriorityMode priority_mode_from_string(const std::string& s);
const char* to_string(PriorityMode m);

/// What hmpc's step solves, and where its low level takes the model sequence
/// J_k, Jdot_k and the priority bounds e* from (docs/formulation.md,
/// section 5). One value instead of interacting booleans: every value is a
/// consistent controller. For hqp (N = 1, no refinement and no plan to
/// shift) ShiftedPlan, Refined and Paper are the same controller; mpc has a
/// single level, ignores the mode and refuses HighLevelOnly (make_controller
/// throws std::invalid_argument).
enum class HierarchyMode {
  /// Default. The refinement's plan of the previous period, shifted by one
  /// step and rolled out from the measured state, is the model sequence; the
  /// high-priority task re-solved in that time-varying model (the
  /// refinement QP) gives e* and the next plan. The fixed-model high level
  /// is solved only without a plan (first step, after a reset or a failed
  /// refinement) or when the refinement fails. Real-time-iteration style.
  ShiftedPlan,
  /// The fixed-model high level every step gives the model sequence; the
  /// refinement QP gives e*.
  Refined,
  /// Algorithm 1 as written: the fixed-model high level every step gives
  /// the model sequence, and e* is its answer evaluated in the low level's
  /// model (no refinement QP).
  Paper,
  /// Diagnostic: the high level's first input is applied, no low level.
  HighLevelOnly,
};
/// "shifted_plan" | "refined" | "paper" | "high_level_only"; throws
/// std::invalid_argument otherwise.
HierarchyMode hierarchy_mode_from_string(const std::string& s);
const char* to_string(HierarchyMode m);

/// A named starting point for ControllerSettings (preset_settings()).
enum class Preset {
  Default,  ///< hmpc's own variant: the defaults of the fields below
  /// The paper's Algorithm 1 as written: forces the fields listed by
  /// paper_preset_fields() (validate() refuses settings that carry this
  /// preset and differ from it in one of them).
  Paper,
};
/// "default" | "paper"; throws std::invalid_argument otherwise.
Preset preset_from_string(const std::string& s);
const char* to_string(Preset p);

/// The task rows' costs (docs/formulation.md, section 3): every term is a
/// squared error divided by a tolerance^2.
struct TaskCostSettings {
  /// Position error that costs as much as one unit of regularisation, m.
  double position_tolerance = 1e-3;
  /// Orientation error that costs the same, rad.
  double orientation_tolerance = 1e-2;
  /// Task-space velocity errors, relative to the pose terms: weight of
  /// |v - v_ref|^2 is velocity_weight * dt^2 / position_tolerance^2
  /// (a velocity error held for one step counts like the pose error it makes).
  double velocity_weight = 1.0;
  /// Terminal-step weight multiplier on the pose rows (1 = none).
  double terminal_weight = 1.0;
  /// Pose-error saturation, in tolerances (0 = off). Each step's free-response
  /// pose error (the error if the joint accelerations were zero: y0_k - yref_k,
  /// k = 1..N) is shortened, direction kept, so that its weighted norm over
  /// the position rows, and separately over the orientation rows, is at most
  /// error_saturation (i.e. error_saturation * position_tolerance, m, and
  /// error_saturation * orientation_tolerance, rad, when every direction is
  /// weighted alike; mpc's secondary directions count with their weight
  /// mpc_secondary_ratio). Errors inside the band are untouched; a reference
  /// far away (out of reach, past a singularity, a large jump) pulls as hard
  /// as one error_saturation tolerances away instead of metres away, so the
  /// answer is no longer pinned to the acceleration bounds and does not flip
  /// between them. The same saturated target enters every level of a
  /// hierarchy (hmpc's priority rows compare errors to it). See
  /// docs/formulation.md, section "Error saturation".
  double error_saturation = 3.0;
  /// The weighted baseline `mpc`: secondary directions weighted by this
  /// factor relative to the high-priority ones (weights squared ratio).
  double mpc_secondary_ratio = 1e-2;
};

/// The joint-space regularisation of every level (docs/formulation.md,
/// section 3).
struct RegularisationSettings {
  /// Joint acceleration regularisation: |qddot|^2 / (acceleration_scale)^2 with
  /// acceleration_scale = accel_fraction * a_max (rad/s^2).
  double accel_fraction = 10.0;
  /// Joint velocity regularisation: |qdot - qdot_ff|^2 / (velocity_scale)^2,
  /// velocity_scale = velocity_fraction * v_max (rad/s), at every step k =
  /// 1..N. Damps motion near singularities and momentum the short horizon
  /// cannot see (paper's R term; qdot_ff: velocity_feedforward).
  double velocity_fraction = 0.3;
  /// true: qdot_ff,k (nv, rad/s) is the joint velocity that follows the
  /// high-priority reference velocity at step k, the least-squares
  /// solution of sum_i w_i (J_i qdot - xdot_ref,k,i)^2 + |qdot|^2_{R_v M_k}
  /// over the high-priority directions i (w_i = 1/position_tolerance^2 or
  /// 1/orientation_tolerance^2, J the model the level's prediction uses
  /// over step k), so the damping resists motion beyond what the task needs
  /// instead of the motion the task needs, and a slow arm does not lag. M_k
  /// is diagonal, 1 + velocity_limit_weight (d / ramp)^2 per joint: a joint
  /// whose limit-margin look-ahead lies d deep in its band (ramp = half the
  /// band) takes a smaller share of that velocity. false: qdot_ff = 0, the
  /// paper's R on qdot (docs/formulation.md, section 3).
  bool velocity_feedforward = true;
  /// The weight of the limit-margin band in qdot_ff's split between joints
  /// (above), >= 0, 0 = none; no effect with LimitMarginSettings::fraction = 0.
  double velocity_limit_weight = 100.0;
  /// Acceleration-change (jerk) penalty sum_k |a_k - a_{k-1}|^2 / (a_max dt / tau)^2
  /// over the horizon, k = 0..N-1, a_{-1} the acceleration applied over the
  /// last period, on levels with N > 1 only (with N = 1, hqp, the term is a
  /// low-pass filter on the command, not a smoothness cost of a planned
  /// trajectory, and it destabilises the loop). tau = jerk_time (s): a jerk
  /// of a_max / tau (a_max reached from zero in tau) costs per step as much
  /// as a position error of position_tolerance; 0 disables it. With
  /// error_saturation it stops the command from chattering between the
  /// acceleration bounds when the task is out of reach or singular (why
  /// this value: docs/formulation.md, "Why these defaults").
  double jerk_time = 0.003;
};

/// The joint-limit margin (docs/formulation.md, "Limit margin"): on every
/// level that tracks secondary directions (hmpc's and hqp's low levels,
/// mpc), a joint whose predicted look-ahead position (free response, steps
/// k = 1..N) lies within `fraction` of its range from a position limit costs
/// (d / tolerance)^2 per step, d (rad) its depth into that band, weighted
/// like a secondary direction (mpc: times mpc_secondary_ratio). So the
/// secondary task gives way before it drives a joint into a limit that the
/// high-priority task may need later; the high level is untouched, and
/// hmpc's priority rows still bound the low level.
struct LimitMarginSettings {
  /// The band, a fraction of each joint's range, in [0, 0.5); 0 = off.
  double fraction = 0.1;
  /// Depth into the band (rad, > 0) that costs as much as a secondary
  /// orientation error of orientation_tolerance.
  double tolerance = 0.3;
  /// Look-ahead in braking times, in [0, 10]: the band is tested and
  /// penalised on q_k,i + T_i v_k,i instead of q_k,i, with T_i = lookahead
  /// v_max,i / a_max,i (s; v_max / a_max is the time joint i needs to stop
  /// from full speed). So a joint that moves toward a limit is slowed before
  /// it enters the band, and one already in the band is led out at a
  /// velocity of about depth / T_i instead of within the 0.1 s horizon.
  double lookahead = 1.0;
};

/// Where and when the planner's work runs (PlannerSettings::mode;
/// docs/performance.md, "Execution model").
enum class PlannerMode {
  /// A replanning's work is cut into slices of at most
  /// PlannerSettings::slice_work units, one slice in each control period
  /// (after that period's command), over L = round(period / dt) periods.
  /// The plan starts from PlannerSettings::start (the state of the step
  /// that began it, by default) and takes effect whole L periods after it
  /// began, at the step that begins the next one, whether or not it has
  /// converged (an unfinished one is its last accepted iterate). The latency is counted
  /// in periods, not in wall time: a run is deterministic.
  Sliced,
  /// Default. The whole replanning inside the step that is due, from that
  /// step's state: that step takes the replanning's milliseconds. (Sliced
  /// moved the jerk and the tracking of some arms: docs/decisions.md, "The
  /// sliced planner as the default".)
  InStep,
};
/// "sliced" | "in_step"; throws std::invalid_argument otherwise.
PlannerMode planner_mode_from_string(const std::string& s);
const char* to_string(PlannerMode m);

/// What a PlannerMode::Sliced replanning starts from (PlannerSettings::
/// start; docs/performance.md, "Execution model").
enum class PlanStartMode {
  /// The prediction of the state at the plan's handover, L periods after
  /// it begins: the plan in effect sampled there (the state the levels are
  /// pulled toward then), its knots timed from the handover. Without a
  /// plan in effect, the state at its begin. Kept fewer random arms than
  /// State (docs/decisions.md, "A sliced plan started from the predicted
  /// state").
  Prediction,
  /// Default. The state of the step that began it, clipped into the
  /// limits, its knots timed from that step: at its handover the plan is L
  /// periods old.
  State,
};
/// "prediction" | "state"; throws std::invalid_argument otherwise.
PlanStartMode plan_start_from_string(const std::string& s);
const char* to_string(PlanStartMode m);

/// The planner (docs/formulation.md, "Planner"). When on (horizon > 0),
/// every `period` the controller plans the joint motion over the next
/// `horizon` seconds from the state it controls: sequential convex
/// programming (the oracle's, docs/oracle.md) on knots `dt` apart, under the
/// controller's joint limits, with the kinematics re-linearised along the
/// plan, warm-started from the last plan. Its cost is the high-priority pose
/// error over the tolerances, plus `secondary_weight` times the secondary
/// one. Every level then pulls its predicted motion toward the plan
/// (`weight`). It sees what a 0.1 s horizon cannot: a slow joint that must
/// start a long acceleration early, a limit the path will need later. Its
/// storage is sized when the controller is built: a replanning allocates
/// nothing, but takes milliseconds (docs/performance.md, "The planner").
struct PlannerSettings {
  /// Look-ahead, s, in [0, 60]; 0 = off.
  double horizon = 2.0;
  /// Knot spacing, s, in [ControllerSettings::dt, 1]; 2 to 1000 knots over
  /// `horizon`. Also the time constant of the pull's position part.
  double dt = 0.1;
  /// Replanning period, s, in [ControllerSettings::dt, horizon].
  double period = 0.1;
  /// Subproblems (QP solves) of one replanning, in [1, 100].
  int iterations = 3;
  /// Weight of the pull toward the plan, times the velocity regularisation
  /// R_v: each level's cost gets
  ///   f sum_k |(v_k - v_plan,k) + (q_k - q_plan,k) / dt|^2_{weight R_v}.
  /// f in [0, 1] is how well the plan keeps the task: 1 while its mean cost
  /// per knot c is at most 1 (an error of one completion tolerance at
  /// every knot), 1 / c^2 beyond, so that a plan that cannot keep the task
  /// (a target out of reach, a path past a singularity) no longer steers;
  /// at f = 0 the levels are those without a planner. f (linearly), and the
  /// plan the targets follow (along a smoothstep), move from the last
  /// replanning's to the new one's over `period`.
  double weight = 100.0;
  /// Weight of the secondary directions in the planner's cost, relative to
  /// the high-priority ones (weights squared ratio), in [0, 1].
  double secondary_weight = 1e-3;
  /// Weight of the limit margin's band (LimitMarginSettings::fraction) in
  /// the planner's cost: a joint LimitMarginSettings::tolerance deep in it
  /// costs this times a high-priority error of one completion tolerance
  /// (0.01 m). So the plan, too, keeps off the limits where the task allows;
  /// it trades the high-priority error for the band at this rate, which is
  /// why it stays small.
  double margin_weight = 0.02;
  /// Weight rho of the accelerations in the planner's cost, > 0: each knot
  /// adds rho |a / a_max|^2, so one joint at full acceleration costs rho
  /// times a high-priority error of one completion tolerance. The task's
  /// residuals do not see the null space, so without it the few subproblems
  /// of a replanning leave the plan's null-space accelerations arbitrary,
  /// and the pull passes them to the arm. The oracle's own weight
  /// (PlanSettings) is far smaller.
  double acceleration_weight = 1e-3;
  /// Where its work runs (PlannerMode).
  PlannerMode mode = PlannerMode::InStep;
  /// What a sliced replanning starts from (PlanStartMode).
  PlanStartMode start = PlanStartMode::State;
  /// PlannerMode::Sliced: the most work of one control period's slice, in
  /// units of one pass along the plan's knots (an evaluation of the
  /// residuals, the build of a subproblem, or one of its interior-point
  /// iterations), in [1, 1000]. A replanning has L = round(period / dt)
  /// slices: one that needs more than L slice_work units is handed over
  /// unfinished.
  int slice_work = 8;
};

/// How the levels are ordered and how the low level keeps the high level's
/// result (docs/formulation.md, section 5).
struct HierarchySettings {
  /// What hmpc's step solves: the model sequence and e* (HierarchyMode).
  HierarchyMode mode = HierarchyMode::ShiftedPlan;
  /// How the low level keeps what the high level achieved (PriorityMode).
  PriorityMode priority = PriorityMode::Inequality;
  /// Numerical slack of the priority rows, m or rad. Keep it tiny: it is
  /// granted again at every control step, so the high-priority error can
  /// ratchet up by it each period.
  double priority_tolerance = 1e-8;
  /// The low level also keeps the high-priority cost terms (it then improves
  /// them with its better model, inside the priority constraint).
  bool low_level_keeps_high_cost = true;
};

/// The joint velocity the controller's prediction starts from
/// (ArmInterfaceSettings::velocity_source; docs/plant.md, "The velocity
/// the controller starts from").
enum class VelocitySource {
  /// The measured joint velocity given to step(), rad/s.
  Measured,
  /// Default. The joint layer's velocity reference, rad/s: the measured velocity of
  /// the first step (after construction or reset()) plus dt times each
  /// command the arm applied since (with command_delay, the command of the
  /// step before), one period per step() call, and each period moved
  /// toward the measured velocity by dt / kCommandVelocityTime of their gap
  /// (so that the first sample's noise and any drift from the joint
  /// layer's own integral fade). It is the velocity an arm whose joint
  /// layer integrates the commands into its position and velocity
  /// references (hmpc's plants, a position-controlled joint fed q_r, v_r)
  /// is told to have while its servo is still closing the gap: the
  /// prediction then starts where the commands act. The position is always
  /// the measured one, so the servo's position error stays in the
  /// feedback. Measured suits a joint layer that starts each period's
  /// reference from the measured state.
  Command,
};
/// VelocitySource::Command's time constant toward the measured velocity,
/// s: long against a servo's settling (0.3-0.4 s for the module servo's
/// slowest joints), short against a task (docs/plant.md, "The velocity the
/// controller starts from").
inline constexpr double kCommandVelocityTime = 3.0;
/// "measured" | "command"; throws std::invalid_argument otherwise.
VelocitySource velocity_source_from_string(const std::string& s);
const char* to_string(VelocitySource v);

/// What the controller is told about the arm's joint interface
/// (docs/plant.md, "Delay and margins"): a datasheet's figures.
struct ArmInterfaceSettings {
  /// The arm applies each command one period after it was computed (a
  /// drive's one-sample delay). The controller then plans from the
  /// measured state predicted one period ahead under the command still
  /// pending (the last one it returned), for the time t + dt: the command
  /// it returns is the one that will act over [t + dt, t + 2 dt], and the
  /// viable box of its first input is that of the predicted state.
  bool command_delay = false;
  /// Where the prediction's starting velocity comes from (VelocitySource).
  VelocitySource velocity_source = VelocitySource::Command;
  /// Stated standard deviation of the measured joint positions (rad, in
  /// [0, 1]) and velocities (rad/s, in [0, 10]). Besides the margins
  /// below, they bound the room of the low level's priority rows
  /// (PriorityMode::Inequality; docs/formulation.md, section 5).
  double position_noise = 0.0;
  double velocity_noise = 0.0;
  /// Stated bound of the joint servo's tracking-error change over one
  /// control period, position (rad) and velocity (rad/s), >= 0: how far the
  /// true state can land from where a perfect servo would put it.
  double servo_position_error = 0.0;
  double servo_velocity_error = 0.0;
  /// Gaussian quantile of the noise margin, in [0, 10] (4.5: a one-sided
  /// tail of 3.4e-6 per sample). The controller keeps the measured state
  /// inside the joint limits tightened by
  ///   margin_q = margin_sigmas (position_noise + dt velocity_noise) + servo_position_error, rad
  ///   margin_v = margin_sigmas velocity_noise + servo_velocity_error, rad/s
  /// so that the true state stays inside the limits themselves
  /// (controller_limits(), safety.hpp; docs/plant.md has the derivation).
  double margin_sigmas = 4.5;
};

/// The step's time budget (docs/performance.md, "Execution model").
struct DeadlineSettings {
  /// Wall time one step() may take, a fraction of dt, in [0, 1]; 0 = no
  /// budget. A step that took longer is reported
  /// (ControlOutput::deadline_miss). The rest of the period is the
  /// caller's (measurement, the arm's interface).
  double budget = 0.5;
  /// Keep the budget: a step that would exceed it degrades
  /// (ControlStatus::Degraded, DeadlineAction), skipping the low level, or
  /// every level, or deferring the planner's slice, from its own measured
  /// stage times, and its QPs stop at the budget's end. These decisions
  /// read the clock, so a run with them is reproducible only while no step
  /// degrades; false (the default: simulation, tests, benchmarks) counts
  /// the misses and changes nothing, so that every run is reproducible.
  bool degrade = false;
};

/// Every level's QP solver.
struct QpLoopSettings {
  /// QpSettings::max_iterations of every level's solver (dual active set:
  /// working-set changes; qpOASES: nWSR; ProxQP: max_iter).
  int max_iterations = 1000;
  bool hot_start = true;
};

/// The one set of controller parameters, in components that each part of
/// the controller reads on its own. setting_fields() describes every field
/// (its settings-file key, range, unit); docs/settings.md lists them, and
/// docs/formulation.md opens with the few a user normally changes.
struct ControllerSettings {
  /// The preset these settings were started from (preset_settings()). Not a
  /// switch by itself: with Preset::Paper, validate() checks that every field
  /// the paper preset forces still holds its value, so a run reported as
  /// "paper" is Algorithm 1.
  Preset preset = Preset::Default;

  double dt = 0.01;  ///< control period and prediction step, s, in [1e-4, 1]
  int N_h = 10;      ///< high-level horizon (steps), in [1, 200]; also the `mpc` horizon
  int N_l = 10;      ///< low-level horizon (steps), in [1, N_h]

  TaskCostSettings task;
  RegularisationSettings regularisation;
  LimitMarginSettings limit_margin;
  PlannerSettings planner;
  HierarchySettings hierarchy;
  ArmInterfaceSettings arm;
  DeadlineSettings deadline;
  QpLoopSettings qp;

  /// Throws std::invalid_argument when a field is out of its range
  /// (setting_fields()), breaks a rule between fields (N_l <= N_h, the
  /// planner's knots and period), or, with preset Paper, differs from a
  /// field the preset forces. The message starts with the field's
  /// settings-file key.
  void validate() const;
};

/// One field of ControllerSettings as a settings file, the Python bindings
/// and docs/settings.md name it: the single description from which the
/// range checks of validate(), the YAML reader and writer
/// (hmpc/io/settings_file.hpp), the bindings and the docs table are made.
class SettingField {
 public:
  enum class Type { Real, Integer, Boolean, Choice };

  const char* key = "";  ///< settings-file key and Python name, e.g. "planner_horizon"
  const char* component =
      "";                   ///< ControllerSettings member holding it ("planner"), "" at top level
  const char* member = "";  ///< its name in the component ("horizon")
  Type type = Type::Real;
  /// Real and Integer: the range [min, max] (an open end where min_open,
  /// max_open); rules between fields (planner_dt >= dt, ...) are validate()'s.
  double min = 0.0, max = 0.0;
  bool min_open = false, max_open = false;
  const char* unit = "";     ///< "s", "m", "rad", "rad/s", "" for none
  const char* summary = "";  ///< one line: what it does (docs, --help, Python)
  /// One of the few settings a user normally changes (docs/formulation.md).
  bool common = false;
  /// Choice: the names it takes, "|"-separated.
  const char* choices = "";

  /// The value as text: "%.17g" for Real (so that it reads back exactly),
  /// the integer, "true"/"false", the choice's name.
  std::string text(const ControllerSettings& s) const;
  /// Real, Integer, Boolean (0 or 1): the value as a number.
  double number(const ControllerSettings& s) const;
  /// Set a Real, Integer (value must be integral and in int's range) or
  /// Boolean (0 or 1) field; throws std::invalid_argument "KEY: ..." on a
  /// type it does not take. Not range-checked (check() does).
  void set_number(ControllerSettings& s, double value) const;
  /// Set a Choice field by name (std::invalid_argument listing the names).
  void set_choice(ControllerSettings& s, const std::string& name) const;
  /// Throws std::invalid_argument "KEY must be in [MIN, MAX] UNIT, got X"
  /// when a Real or Integer field is outside its range (not finite, too).
  void check(const ControllerSettings& s) const;
  /// "[MIN, MAX] UNIT", or the choices, for messages and docs.
  std::string range_text() const;

 private:
  friend struct SettingFieldTable;  // setting_fields() (src/control/settings.cpp)
  // The field's storage: the one of these its type needs.
  double& (*real_ref_)(ControllerSettings&) = nullptr;
  int& (*int_ref_)(ControllerSettings&) = nullptr;
  bool& (*bool_ref_)(ControllerSettings&) = nullptr;
  std::string (*choice_get_)(const ControllerSettings&) = nullptr;
  void (*choice_set_)(ControllerSettings&, const std::string&) = nullptr;
};

/// Every field of ControllerSettings but `preset`, in the order of the
/// struct and its components.
const std::vector<SettingField>& setting_fields();
/// The field of that settings-file key, or nullptr.
const SettingField* find_setting_field(const std::string& key);
/// The settings that differ from `base`, as a settings file (`key: value`
/// lines, a `preset:` line first when it differs), so that
/// parse_controller_settings(to_settings_yaml(s, base), ..., base) == s.
std::string to_settings_yaml(const ControllerSettings& s,
                             const ControllerSettings& base = ControllerSettings{});
/// docs/settings.md's table (markdown): every field with its key, default,
/// range and unit, and summary; the common ones first (only those with
/// `common_only`: docs/formulation.md's opening table).
std::string settings_markdown(bool common_only = false);

/// The settings of a preset: Default is ControllerSettings{}; Paper is the
/// defaults with every field of paper_preset_fields() at its paper value.
ControllerSettings preset_settings(Preset p);

/// One field the paper preset forces: its name (the settings-file key), the
/// value as text, and why (docs/formulation.md, "The paper preset").
struct PresetField {
  const char* name;
  const char* value;
  const char* why;
};
/// The fields forced by Preset::Paper, in the order validate() checks them.
const std::vector<PresetField>& paper_preset_fields();

/// Settings files (YAML): load_controller_settings, in the io layer
/// (hmpc/io/settings_file.hpp).

}  // namespace hmpc
