#pragma once
/// \file controller.hpp
/// The three controllers behind one interface: `hmpc` (hierarchical MPC:
/// the paper's Algorithm 1, or with the default settings hmpc's own variant
/// of it, docs/formulation.md), `mpc` (weighted single-level MPC) and `hqp`
/// (hierarchical QP, horizon 1).
///
/// setup (constructor: every matrix and QP sized) -> step() per control
/// period, which allocates nothing and never throws.
///
/// One hmpc step runs five stages, in the paper's order:
///   1. nominal trajectory: the high-level MPC with the model fixed at the
///      measured state (Algorithm 1), or the last period's refined plan
///      shifted by one step (HierarchyMode::ShiftedPlan);
///   2. linearisation: J_k, Jdot_k along the nominal trajectory, condensed
///      into the low level's prediction;
///   3. priority targets: what the high-priority task achieves in that
///      model (the refinement QP, HierarchyMode ShiftedPlan and Refined, or
///      the high level's answer, Paper), as bounds of the low level's priority rows;
///   4. the low level: the secondary task under the priority rows;
///   5. the command: its first input, projected into the viable box.
#include <memory>

#include "hmpc/common.hpp"
#include "hmpc/control/settings.hpp"
#include "hmpc/qp/qp.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/task/trajectory.hpp"

namespace hmpc {

enum class ControlStatus {
  Ok,             ///< the controller's QP answer was applied
  Fallback,       ///< a fallback command was applied (see FallbackReason)
  RejectedState,  ///< t outside the accepted span (accepts_step_time), or the measured
                  ///< state non-finite or wrong-sized: zero command
  /// The step's time budget (DeadlineSettings::budget) would have been
  /// exceeded: a reduced command was applied (ControlOutput::deadline says
  /// which), inside the same viable bounds as every command.
  Degraded,
};
const char* to_string(ControlStatus s);

enum class FallbackReason {
  None,
  QpMaxIterations,   ///< a level hit its iteration cap
  QpInfeasible,      ///< a level reported infeasibility
  QpNumericalError,  ///< a level failed numerically
  NonFiniteCommand,  ///< the QP answer had NaN/inf
  StateOutOfLimits,  ///< the measured state is not viable: braking
  Count
};
const char* to_string(FallbackReason r);

/// What a step left out to keep its time budget (DeadlineSettings::budget;
/// docs/performance.md, "Execution model"). Decided before each part from
/// the time spent so far and a decaying maximum of that part's own
/// measured times; a QP that reaches the budget's end stops there.
enum class DeadlineAction {
  None,
  /// The low level was not solved (or stopped at the budget): the command
  /// is the high-priority answer's first input (hmpc: the refinement's or
  /// the high level's), which keeps the primary task.
  SkippedLowLevel,
  /// No level was solved (or the first one stopped at the budget): the
  /// command is the last solved step's predicted input for this period
  /// (its plan shifted by the periods since), or braking without one.
  LastPlan,
};
const char* to_string(DeadlineAction a);

/// Wall-clock time of one step() by stage, microseconds (steady_clock).
/// Stages as in the file comment; work is counted where it runs:
///  - nominal: hmpc's high level (build, solve, rollout) or the plan shift;
///    mpc's one QP (build, solve); hqp's high level;
///  - planning: the planner's update before the levels (its targets; with
///    PlannerMode::InStep a replanning every planner_period) and its slice
///    after the command (PlannerMode::Sliced); 0 when the planner is off;
///  - linearisation: the measured state's validation and kinematics, the
///    model along the nominal trajectory and its condensed prediction;
///  - priority: the refinement (build, solve; and the high level when the
///    refinement failed on a shifted plan), the low level's constraints,
///    targets and priority rows;
///  - low_level: the low level's cost and solve;
///  - command: the fallback logic, the projection and the predictions.
/// A step that ends early (a rejected state, a failed level: the arm
/// brakes) charges the rest to the stage it ended in. total is the whole
/// call; the stages sum to it up to rounding.
struct StepTimings {
  double planning = 0.0;  ///< the planner's update (PlannerSettings::horizon)
  double nominal = 0.0;
  double linearisation = 0.0;
  double priority = 0.0;
  double low_level = 0.0;
  double command = 0.0;
  double total = 0.0;
};

/// Result of one control step. `qddot` (size nv, rad/s^2) is the joint
/// acceleration to apply over the next period (over the one after it with
/// command_delay). With VelocitySource::Measured it lies inside
/// viable_acceleration_bounds() of the measured state (with command_delay,
/// its prediction) in the controller's tightened limits, or in the robot's
/// own for a joint beyond those (safety.hpp). With VelocitySource::Command,
/// per joint, inside the intersection of those bounds and the bounds of the
/// state the step plans from (the measured position with the commands'
/// velocity, or its prediction) where the two meet, else inside the
/// measured state's alone. A rejected step (ControlStatus::RejectedState)
/// returns zero.
struct ControlOutput {
  Vector qddot;
  ControlStatus status = ControlStatus::Ok;
  FallbackReason reason = FallbackReason::None;
  int qp_iterations = 0;  ///< summed over the levels
  QpStatus high_status = QpStatus::NotSetup;
  QpStatus low_status = QpStatus::NotSetup;  ///< NotSetup for `mpc` (single level)
  StepTimings timings;                       ///< of this step, us
  /// What the step left out to keep its budget (None unless status is
  /// Degraded).
  DeadlineAction deadline = DeadlineAction::None;
  /// The step took longer than its budget (DeadlineSettings::budget > 0),
  /// measured over the whole call (timings.total).
  bool deadline_miss = false;
  /// The planner's slice was left for a later period to keep the budget.
  bool planner_deferred = false;
};

/// The times step() accepts, s. |t| <= kMaxStepTime, so that t + k dt keeps
/// a resolution far below any control period; and, after an accepted step
/// at t_last, t_last <= t <= t_last + kMaxTimeAdvance: time does not run
/// backwards, and a jump longer than the longest planner horizon is no
/// longer a control loop. reset() forgets t_last (a new time base).
inline constexpr double kMaxStepTime = 1e9;
inline constexpr double kMaxTimeAdvance = 60.0;
/// Whether step() accepts time t after an accepted step at t_last (`first`:
/// no step accepted since construction or reset()).
constexpr bool accepts_step_time(double t, double t_last, bool first) noexcept {
  if (!(t >= -kMaxStepTime && t <= kMaxStepTime)) return false;  // NaN too
  return first || (t >= t_last && t - t_last <= kMaxTimeAdvance);
}

/// Predicted joint trajectories of the last step (for tests and plots):
/// q, qdot at steps 0..N (column k), qddot at steps 0..N-1.
struct Prediction {
  Matrix q, qdot, qddot;
};

class Controller {
 public:
  Controller() = default;
  // Polymorphic and holding pointers into itself: not copyable.
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;
  virtual ~Controller() = default;
  /// "hmpc", "mpc", "hqp" (to_string of its ControllerKind), or another
  /// source of commands' name (the oracle's replay: "oracle").
  virtual const char* name() const = 0;
  /// One control period at time t (s), measured joint state (q, v).
  /// A time outside accepts_step_time() is RejectedState. The reference is sampled at t + k dt for
  /// k = 1..N; with ArmInterfaceSettings::command_delay the controller plans from the state
  /// predicted at t + dt under its pending command, and samples the
  /// reference at t + dt + k dt. v is used as ArmInterfaceSettings::velocity_source says (with
  /// VelocitySource::Command, at the anchor and through a slow pull only). No allocation, no throw.
  virtual ControlStatus step(double t, const Eigen::Ref<const Vector>& q,
                             const Eigen::Ref<const Vector>& v, const TaskReference& reference,
                             ControlOutput& out) noexcept = 0;
  /// Forget warm starts (e.g. after a jump in the state), the plan and the
  /// last step's time: the next step may start a new time base (and, with
  /// VelocitySource::Command, anchors the commands' velocity anew). After
  /// it the controller returns what a new one would for the same inputs,
  /// except that with command_delay the command still pending on the arm
  /// is kept, and with DeadlineSettings::degrade the stages' measured cost
  /// estimates are kept. Statistics (the planner's counts) are not reset.
  virtual void reset() noexcept = 0;
  /// The trajectory the last step's model was linearised along: hmpc's high
  /// level's prediction (N_h + 1 columns) or, with HierarchyMode::ShiftedPlan, the
  /// refinement's shifted plan (N_l + 1 columns); mpc's and hqp's own.
  virtual const Prediction& high_prediction() const = 0;
  /// The applied level's last predicted trajectory (the low level for hmpc/hqp).
  virtual const Prediction& prediction() const = 0;
  const ControllerSettings& settings() const { return settings_; }

 protected:
  ControllerSettings settings_;
};

/// The controllers' QP solver unless told otherwise: hmpc's own dual
/// active-set solver (src/qp/dual_active_set.cpp), chosen over qpOASES, the
/// paper's solver: the same optima to rounding, no allocation per solve, and
/// faster on hmpc's QPs (docs/performance.md, docs/qp.md). qpOASES and
/// ProxSuite stay selectable.
inline constexpr QpBackend kDefaultQpBackend = QpBackend::DualActiveSet;

/// Build a controller for `model`; settings are validated (std::invalid_argument).
/// `backend` selects the QP solver (kDefaultQpBackend unless given).
std::unique_ptr<Controller> make_controller(ControllerKind kind, const RobotModel& model,
                                            const ControllerSettings& settings,
                                            QpBackend backend = kDefaultQpBackend);
/// Same, with every QP solver made by `factory` (fault injection, own backends).
std::unique_ptr<Controller> make_controller(ControllerKind kind, const RobotModel& model,
                                            const ControllerSettings& settings,
                                            const QpSolverFactory& factory);

}  // namespace hmpc
