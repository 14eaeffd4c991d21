#pragma once
/// \file run.hpp
/// The closed loop: robot model -> task -> controller -> plant -> metrics.
/// ClosedLoop is the one driver (setup, then one step() per control
/// period); run_closed_loop() records a whole run through it into a per-step
/// log and a summary (their files: hmpc/io/run_files.hpp). Every command of
/// the CLI (run, compare, sweep, bench, pick-and-place tasks) goes through it.
#include <array>
#include <atomic>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hmpc/control/controller.hpp"
#include "hmpc/eval/metrics.hpp"
#include "hmpc/eval/oracle.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/sim/plant.hpp"
#include "hmpc/task/trajectory.hpp"

namespace hmpc {

/// One control period as ClosedLoop::step() ran it: the true state at t,
/// its end-effector pose and errors against the reference at t, the command
/// the controller computed from the measured state at t, and what the plant
/// did with it over [t, t + dt].
struct LoopStep {
  int k = 0;                        ///< period index, t = k dt
  double t = 0.0;                   ///< s
  Vector q, v;                      ///< true state at t, rad, rad/s (size nv)
  Vector measured_q, measured_v;    ///< what the controller was given at t
  Vector3 p = Vector3::Zero();      ///< ee position (world), m
  Matrix3 R = Matrix3::Identity();  ///< ee orientation (world)
  TaskSample ref;                   ///< the reference at t
  Vector3 ep = Vector3::Zero();     ///< |p - p_ref| per world axis, m
  Vector3 eo = Vector3::Zero();     ///< |log(R R_ref^T)| per world axis, rad
  ControlOutput out;                ///< command (rad/s^2), statuses, stage timings
  double solve_us = 0.0;            ///< wall time of Controller::step, us
  /// Plant's report of the period; Ok when the state was rejected (the
  /// plant did not advance).
  PlantStatus plant_status = PlantStatus::Ok;
  Vector tau;  ///< joint torques at the period's last servo tick, N m (zeros: kinematic)
  double torque_ratio = 0.0;           ///< largest |tau| / limit of the period (applied, <= 1)
  double demanded_torque_ratio = 0.0;  ///< the same before the clamp
};

/// Called by run_closed_loop after every period with what ClosedLoop::step()
/// saw (a second controller timed on the same states, a live plot). May be
/// empty.
using LoopObserver = std::function<void(const LoopStep&)>;

struct RunOptions {
  ControllerKind controller = ControllerKind::Hmpc;
  /// Replay the oracle instead of running `controller`: the setup plans the
  /// whole run offline (plan_oracle, hmpc/eval/oracle.hpp; the best
  /// high-priority tracking any controller could achieve), and the loop
  /// replays the plan open loop. Kinematic plant only; RunSummary::controller
  /// is then "oracle".
  bool replay_oracle = false;
  ControllerSettings settings;
  /// The oracle's planner (replay_oracle). Its scales are set from
  /// the completion tolerances below when the loop plans.
  PlanSettings oracle;
  /// The plant (plant.hpp): the joint double integrator (default) or MuJoCo
  /// physics with the 1 kHz joint layer (servo.profile: ideal or module).
  PlantKind plant = PlantKind::Kinematic;
  /// Delay, noise, model error, payload of the plant (combinable; the last
  /// two need the mujoco plant).
  PlantOptions disturbances;
  ServoSettings servo;  ///< the mujoco plant's joint layer (its profile: ideal | module)
  /// The controller is told what a datasheet would tell it: the plant's
  /// command delay, noise levels and stated servo tracking error enter its
  /// settings (command_delay, position_noise, velocity_noise,
  /// servo_position_error, servo_velocity_error; each the larger of the
  /// settings' and the plant's): the delay is compensated, the limits get
  /// their margins. false: it runs with `settings` as given, unaware.
  bool inform_controller = true;
  QpBackend backend = kDefaultQpBackend;
  /// When set, makes every QP solver of the controller instead of `backend`
  /// (fault injection in tests, a backend of the user's own).
  QpSolverFactory solver_factory;
  /// The task is achieved when the high-priority errors stay below these
  /// at every step (position: norm over the high directions, m; orientation: rad).
  double completion_position_tolerance = 0.01;
  double completion_orientation_tolerance = 0.1;
  /// Extra time simulated after the task's end, s (the reference holds the end pose).
  double settle_time = 0.0;
  /// Tolerance above a limit before a step counts as a violation.
  double violation_tolerance = 1e-6;
  /// Polled once per step when set: a nonzero value (a signal number, the
  /// CLI's SIGINT / SIGTERM handler) ends the run early with
  /// RunSummary::interrupted. May be null.
  const std::atomic<int>* stop = nullptr;
  LoopObserver observer;
  /// Throws std::invalid_argument naming the field: the settings', the
  /// disturbances' and the servo's validate(), the module servo on the
  /// kinematic plant (servo.profile), settle_time finite and >= 0,
  /// the completion tolerances finite and > 0, violation_tolerance finite
  /// and >= 0; the oracle's settings, and with replay_oracle the
  /// kinematic plant without delay, noise, model error or payload (field
  /// "controller"). ClosedLoop, run_step_count (so check_run and
  /// run_closed_loop) call it first.
  void validate() const;
};

/// What runs: "hmpc" | "mpc" | "hqp" (RunOptions::controller) or "oracle"
/// (RunOptions::replay_oracle). Throws std::invalid_argument listing them.
void set_runner(RunOptions& options, const std::string& name);
/// The name set_runner() takes for what `options` runs.
std::string runner_name(const RunOptions& options);

/// `task` anchored at `model`'s home pose (its start frame there), as
/// ClosedLoop runs it: for a second controller stepped on the same loop.
TaskReference home_anchored_reference(const RobotModel& model, const TaskSpec& task);

/// The closed-loop driver. Setup (constructor) builds the controller (told
/// the plant's delay and noise when RunOptions::inform_controller), the
/// plant at the robot's home at rest and the task reference anchored at the
/// home pose; throws on bad settings or options. With RunOptions::replay_oracle
/// the setup plans the whole run (plan_oracle over run_step_count steps,
/// within controller_limits()) and the controller replays the plan. step() runs one period; it
/// does not allocate and does not throw.
class ClosedLoop {
 public:
  ClosedLoop(const RobotModel& model, const TaskSpec& task, const RunOptions& options);
  ClosedLoop(const ClosedLoop&) = delete;
  ClosedLoop& operator=(const ClosedLoop&) = delete;

  /// One period at t = steps() dt: pose errors of the true state, the
  /// controller's step on the measured state, the plant's step. Returns
  /// false when the loop cannot go on: the controller rejected the state
  /// (the plant did not advance) or the plant diverged.
  bool step() noexcept;
  /// The last period step() ran.
  const LoopStep& last() const noexcept { return step_; }
  int steps() const noexcept { return k_; }  ///< periods run so far
  double dt() const noexcept { return settings_.dt; }

  const RobotModel& model() const noexcept { return model_; }
  Controller& controller() noexcept { return *controller_; }
  Plant& plant() noexcept { return *plant_; }
  const Plant& plant() const noexcept { return *plant_; }
  const TaskReference& reference() const noexcept { return reference_; }
  /// The controller's settings as it runs them (after inform_controller).
  const ControllerSettings& settings() const noexcept { return settings_; }
  /// The limits the controller keeps the measured state in (controller_limits()).
  const JointLimits& controller_limits() const noexcept { return controller_limits_; }
  /// How the oracle's plan was found; null unless RunOptions::replay_oracle.
  const PlanInfo* oracle_info() const noexcept { return oracle_ ? &*oracle_ : nullptr; }

 private:
  RobotModel model_;
  ControllerSettings settings_;
  JointLimits controller_limits_;
  std::optional<PlanInfo> oracle_;
  KinematicsData kin_;
  TaskReference reference_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<Plant> plant_;
  LoopStep step_;
  int k_ = 0;
};

/// Most control steps of one run (run_step_count): the log alone holds
/// steps x (24 + 3 nv) doubles, about 0.4 GB for a 7-DoF arm at the limit.
inline constexpr long long kMaxRunSteps = 1000000;

/// Control steps of a run of `task` with `options`:
/// ceil((duration + settle_time) / dt) + 1. Throws InputError (the task's
/// file, field "duration") when that is more than kMaxRunSteps or not
/// finite; run_closed_loop checks it before allocating anything, and the
/// CLI before it creates an output directory.
int run_step_count(const TaskSpec& task, const RunOptions& options);

/// Per-step log, preallocated before the loop (row k = step k).
/// Columns of `data`: see log_columns(): t, phase, q_j, qd_j, qdd_j, p_, pref_,
/// rv_, rvref_, ep_, eo_ (x y z each), solve_us, status, held (1 while the
/// carried object is held), tilt (its tilt, rad; 0 when not held); on a plant
/// with dynamics also tau_j (N m, at the period's last servo tick).
/// q_j, qd_j are the true state at t.
struct RunLog {
  std::vector<std::string> columns;
  Matrix data;  ///< steps x columns
  int steps = 0;
};
std::vector<std::string> log_columns(int nv, bool torques = false);

struct LimitViolations {
  int position = 0, velocity = 0, acceleration = 0;
  double worst_position = 0, worst_velocity = 0, worst_acceleration = 0;  ///< excess
  int total() const { return position + velocity + acceleration; }
};

/// One task phase of a run (the steps whose reference lies in the phase's
/// window; the last phase also gets the settle steps).
struct PhaseSummary {
  std::string name;
  double t_begin = 0, t_end = 0;  ///< s
  std::string gripper_event;      ///< "", "open", "close"
  int steps = 0;                  ///< steps executed in the window
  /// Every step of the window executed and the phase's high-priority errors
  /// (norms over its high position / orientation directions) stayed within
  /// the completion tolerances at each of them.
  bool completed = false;
  std::array<Stats, 4> position_error;     ///< x, y, z, norm, m (all directions)
  std::array<Stats, 4> orientation_error;  ///< x, y, z, norm, rad, world axes
  double max_high_position_error = 0;      ///< m, over the high directions
  double max_high_orientation_error = 0;   ///< rad, over the high directions
  double first_violation_t = -1;           ///< s, first step out of tolerance; -1 if none
};

/// A gripper event as it happened: the pose error of the true state at the
/// step it fired (the first step with t >= the phase's t_end).
struct GripperEventRecord {
  std::string phase, event;      ///< event: "open" | "close"
  double t = 0;                  ///< s
  double position_error = 0;     ///< |p - p_ref|, m
  double orientation_error = 0;  ///< norm over the phase's high orientation directions, rad
};

/// Names of RunSummary::stage_time_us's entries (StepTimings' fields).
inline constexpr std::array<const char*, 6> kStageNames = {
    "nominal", "linearisation", "priority", "low_level", "command", "planning"};

struct RunSummary {
  std::string robot, task, controller;
  /// The controller's settings preset and modes, by name (to_string of
  /// ControllerSettings::preset, hierarchy_mode, priority_mode).
  std::string preset, hierarchy_mode, priority_mode;
  /// TaskSpec::speed: how much faster than its file the task ran.
  double task_speed = 1.0;
  int dof = 0;
  int steps = 0;
  double dt = 0;
  /// Ran to the end, the high-priority errors stayed in tolerance, at least
  /// one step was not a fallback, and the arm moved (unless the reference
  /// never did): a run whose every command was the braking fallback, or
  /// that stood still beside a moving reference, did not complete whatever
  /// its errors read.
  bool completed = false;
  bool ran_to_end = false;                 ///< every step executed (no rejected state, no stop)
  bool interrupted = false;                ///< ended early by RunOptions::stop
  std::array<Stats, 4> position_error;     ///< x, y, z, norm: |p - p_ref|, m
  std::array<Stats, 4> orientation_error;  ///< x, y, z, norm: |log(R R_ref^T)^vee|, rad, world axes
  LimitViolations violations;
  double peak_qdot = 0, peak_qddot = 0, peak_jerk = 0;  ///< max over joints and steps
  Stats solve_time_us;                                  ///< per control step, all levels
  /// Per control step, by stage of Controller::step (StepTimings, us), in
  /// the order of kStageNames.
  std::array<Stats, 6> stage_time_us;
  int fallbacks = 0;
  std::array<int, static_cast<int>(FallbackReason::Count)> fallback_reasons{};
  /// The step's time budget (DeadlineSettings::budget, s; 0: none), the
  /// steps whose own measured time exceeded it (ControlOutput::
  /// deadline_miss), those that degraded to keep it (ControlStatus::
  /// Degraded) by DeadlineAction, and the planner slices deferred.
  double deadline_budget = 0;
  int deadline_misses = 0;
  int degraded_skipped_low_level = 0, degraded_last_plan = 0;
  int planner_deferred = 0;
  /// RunOptions::replay_oracle: how its plan was found (summary.json "oracle").
  std::optional<PlanInfo> oracle;
  int qp_iterations_max = 0;
  JointLimits limits;
  /// The limits the controller kept the measured state in: `limits` minus
  /// the safety margins (controller_limits()); violations count on `limits`.
  JointLimits controller_limits;

  // --- the plant ---
  std::string plant = "kinematic";  ///< to_string(PlantKind)
  std::string servo = "none";       ///< servo_name(): "none" (kinematic) | "ideal" | "module"
  PlantOptions disturbances;        ///< what was on
  bool controller_informed = true;  ///< RunOptions::inform_controller
  bool plant_diverged = false;      ///< the physics went non-finite: the run ended there
  /// Joint torques (zero on the kinematic plant): largest |tau| / limit
  /// over joints and servo ticks (applied: <= 1; demanded: before the clamp),
  /// periods with a clamped torque, clamped (joint, tick) pairs.
  double torque_max_ratio = 0, torque_max_demanded_ratio = 0;
  long torque_saturated_steps = 0, torque_clamps = 0;
  Vector effort_limit;  ///< N m, size nv (+inf on the kinematic plant)

  // --- multi-phase tasks (one entry per TaskSpec phase; also for single-phase tasks) ---
  std::vector<PhaseSummary> phases;
  bool all_phases_completed = false;
  std::string failed_phase;  ///< name of the first phase not completed; "" if none
  std::vector<GripperEventRecord> gripper_events;
  /// Position error (m) at the first `close` / last `open` event; NaN if the
  /// task has none.
  double grasp_position_error = std::numeric_limits<double>::quiet_NaN();
  double place_position_error = std::numeric_limits<double>::quiet_NaN();
  /// Carried object (rigid grasp from a `close` until the next `open`): its
  /// pose is the ee pose times the constant grasp offset, with its up axis
  /// along world z at the grasp. Tilt = angle between its up axis and world
  /// z, rad, measured at every step while held.
  double max_tilt = 0;
  int held_steps = 0;
};

struct RunResult {
  RunSummary summary;
  RunLog log;
};

/// Throws what run_closed_loop(model, task, options) would throw before its
/// first step (settings, disturbances, limit margins against the robot's
/// limits, the plant's model, the step count), without running it: for a
/// caller that must refuse bad input before it writes anything. Builds the
/// loop once (a MuJoCo plant compiles its model).
void check_run(const RobotModel& model, const TaskSpec& task, const RunOptions& options);

/// Run `task` on `model` in closed loop. Throws InputError/invalid_argument
/// on bad settings or a run longer than kMaxRunSteps, never inside the loop.
RunResult run_closed_loop(const RobotModel& model, const TaskSpec& task, const RunOptions& options);

/// Smoothness and path diagnosis of a finished run, from its log (the
/// measured states and applied commands of every step).
struct RunDiagnosis {
  /// RMS over joints and steps of (qddot_k - qddot_{k-1}) / dt, rad/s^3.
  double rms_jerk = 0;
  /// Steps x joints where the command changed by more than max(a_max) in one
  /// period, split into those the braking-viability box forced (the last
  /// command lay outside this step's box, safety.hpp: any command that
  /// brakes in time jumps) and the controller's own (free).
  int jumps_free = 0, jumps_forced = 0;
  /// First step whose position error norm exceeded `lost_threshold` (-1:
  /// never), its time (s), and the smallest singular value of the position
  /// rows of J there (m/rad).
  int lost_step = -1;
  double lost_t = 0, lost_sigma_min = 0;
  /// Smallest singular value of J's position rows over the run, and when.
  double sigma_min = 0, sigma_min_t = 0;
  /// Worst position error norm (m), when, and the joint closest to a
  /// position limit then with its distance (rad).
  double worst_error = 0, worst_t = 0;
  int worst_limit_joint = 0;
  double worst_limit_distance = 0;
  double end_error = 0;  ///< position error norm at the last step, m
};

/// Diagnose `run` of `model` (log columns as log_columns()). O(steps) pose
/// Jacobians; allocates (a post-run analysis, not for the control loop).
RunDiagnosis diagnose_run(const RobotModel& model, const RunResult& run,
                          double lost_threshold = 0.01);

}  // namespace hmpc
