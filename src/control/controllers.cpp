// The three controllers: hmpc (hierarchical MPC), mpc (weighted), hqp (horizon 1).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "hmpc/control/controller.hpp"
#include "hmpc/control/safety.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "level.hpp"
#include "planner.hpp"

namespace hmpc {

const char* to_string(ControlStatus s) {
  switch (s) {
    case ControlStatus::Ok:
      return "ok";
    case ControlStatus::Fallback:
      return "fallback";
    case ControlStatus::RejectedState:
      return "rejected_state";
    case ControlStatus::Degraded:
      return "degraded";
  }
  return "?";
}

const char* to_string(DeadlineAction a) {
  switch (a) {
    case DeadlineAction::None:
      return "none";
    case DeadlineAction::SkippedLowLevel:
      return "skipped_low_level";
    case DeadlineAction::LastPlan:
      return "last_plan";
  }
  return "?";
}

const char* to_string(FallbackReason r) {
  switch (r) {
    case FallbackReason::None:
      return "none";
    case FallbackReason::QpMaxIterations:
      return "qp_max_iterations";
    case FallbackReason::QpInfeasible:
      return "qp_infeasible";
    case FallbackReason::QpNumericalError:
      return "qp_numerical_error";
    case FallbackReason::NonFiniteCommand:
      return "non_finite_command";
    case FallbackReason::StateOutOfLimits:
      return "state_out_of_limits";
    case FallbackReason::Count:
      break;
  }
  return "?";
}

namespace {

FallbackReason reason_of(QpStatus s) {
  switch (s) {
    case QpStatus::Solved:
      return FallbackReason::None;
    case QpStatus::MaxIterations:
      return FallbackReason::QpMaxIterations;
    case QpStatus::Infeasible:
      return FallbackReason::QpInfeasible;
    default:
      return FallbackReason::QpNumericalError;
  }
}

/// Times the stages of one step into a StepTimings: begin(stage) charges
/// the time since the previous mark to the stage in progress and starts
/// `stage`; the destructor charges the rest to the stage in progress (also
/// on an early return), sets the total and whether it exceeded budget_us
/// (us; 0: no budget). The measured state's validation and kinematics are
/// in progress from construction (linearisation).
class StageClock {
 public:
  using Clock = std::chrono::steady_clock;
  StageClock(StepTimings& t, double budget_us, bool& miss) noexcept
      : t_(t), budget_us_(budget_us), miss_(miss), start_(Clock::now()), last_(start_) {
    t_ = StepTimings{};
    miss_ = false;
  }
  StageClock(const StageClock&) = delete;
  StageClock& operator=(const StageClock&) = delete;
  ~StageClock() {
    const auto now = Clock::now();
    t_.*current_ += us(now - last_);
    t_.total = us(now - start_);
    miss_ = budget_us_ > 0 && t_.total > budget_us_;
  }
  /// us since construction.
  double elapsed() const noexcept { return us(Clock::now() - start_); }
  /// The time point `offset_us` after construction.
  Clock::time_point after(double offset_us) const noexcept {
    return start_ + std::chrono::duration_cast<Clock::duration>(
                        std::chrono::duration<double, std::micro>(offset_us));
  }
  void begin(double StepTimings::*stage) noexcept {
    const auto now = Clock::now();
    t_.*current_ += us(now - last_);
    last_ = now;
    current_ = stage;
  }

 private:
  static double us(Clock::duration d) {
    return std::chrono::duration<double, std::micro>(d).count();
  }
  StepTimings& t_;
  double budget_us_;
  bool& miss_;
  Clock::time_point start_, last_;
  double StepTimings::*current_ = &StepTimings::linearisation;
};

/// What every controller shares: the model, its limits tightened by the
/// safety margins, a kinematics workspace, the delay compensation, the
/// viable bounds of the first input, the safety net of the command.
class ControllerBase : public Controller {
 public:
  ControllerBase(const RobotModel& model, const ControllerSettings& settings)
      : model_(model), kin_(model) {
    settings.validate();
    settings_ = settings;
    limits_ = controller_limits(model.limits(), settings);
    dv_ = limit_margins(settings).velocity;
    const int nv = model.nv();
    a0_lb_ = Vector::Zero(nv);
    a0_ub_ = Vector::Zero(nv);
    keep_lb_ = Vector::Zero(nv);
    keep_ub_ = Vector::Zero(nv);
    meas_lb_ = Vector::Zero(nv);
    meas_ub_ = Vector::Zero(nv);
    q_meas_ = Vector::Zero(nv);
    v_meas_ = Vector::Zero(nv);
    a_applied_ = Vector::Zero(nv);
    pending_ = Vector::Zero(nv);
    q_pred_ = Vector::Zero(nv);
    v_pred_ = Vector::Zero(nv);
    v_cmd_ = Vector::Zero(nv);
    a_arm_ = Vector::Zero(nv);
    const int N_max = std::max(settings.N_h, settings.N_l);
    planner_ = std::make_unique<detail::Planner>(model, limits_, settings, N_max);
    budget_us_ = settings.deadline.budget * settings.dt * 1e6;
    keep_us_ = settings.deadline.degrade ? budget_us_ : 0.0;
    last_plan_ = Vector::Zero(N_max * nv);
  }

  /// Forget the warm starts and the last applied acceleration (the
  /// acceleration-change penalty then starts from rest); with
  /// VelocitySource::Command the next step anchors the commands' velocity
  /// on its measurement. The pending command of a delayed arm is a fact of
  /// the arm, not a warm start: kept.
  void reset() noexcept final {
    a_applied_.setZero();
    have_v_cmd_ = false;  // VelocitySource::Command re-anchors on the next measurement
    have_time_ = false;
    have_last_plan_ = false;
    planner_->reset();
    reset_levels();
  }

  /// Validate the measured state; with command_delay, predict it one period
  /// ahead under the pending command; bound the first input; run the
  /// controller's stages on the (predicted) state.
  ControlStatus step(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                     const TaskReference& reference, ControlOutput& out) noexcept final {
    StageClock clock(out.timings, budget_us_, out.deadline_miss);
    out.deadline = DeadlineAction::None;
    out.planner_deferred = false;
    ++last_plan_age_;
    if (!begin_step(t, q, v, out)) {
      // The period that ended still counts in the commands' velocity (no
      // pull: v may be non-finite). The arm gets the zero command (with a
      // delay, the pending one first).
      if (have_v_cmd_) v_cmd_ += settings_.dt * a_arm_;
      if (settings_.arm.command_delay)
        a_arm_ = pending_;
      else
        a_arm_.setZero();
      pending_.setZero();
      return out.status;
    }
    const Eigen::Ref<const Vector> v0 = start_velocity(v);
    const bool from_command = settings_.arm.velocity_source == VelocitySource::Command;
    if (settings_.arm.command_delay) {
      const double dt = settings_.dt;
      predict_over_delay(q, v0, q_pred_, v_pred_);
      bound_first_input(q_pred_, v_pred_);
      if (from_command) {
        predict_over_delay(q, v, q_meas_, v_meas_);
        keep_measured_viable(q_meas_, v_meas_);
      }
      plan(t + dt, q_pred_, v_pred_, reference, clock);
      run_stages(t + dt, q_pred_, v_pred_, reference, out, clock);
    } else {
      bound_first_input(q, v0);
      if (from_command) keep_measured_viable(q, v);
      plan(t, q, v0, reference, clock);
      run_stages(t, q, v0, reference, out, clock);
    }
    a_arm_ = settings_.arm.command_delay ? pending_ : out.qddot;
    pending_ = out.qddot;
    // The planner's slice (PlannerMode::Sliced) after the command: this
    // period's command does not wait for it. Left for a later period when
    // it would not fit in the budget.
    if (planner_->enabled()) {
      if (fits(cost_slice_, clock)) {
        clock.begin(&StepTimings::planning);
        const double t0 = clock.elapsed();
        planner_->work(reference);
        remember(cost_slice_, clock.elapsed() - t0);
      } else {
        out.planner_deferred = true;
      }
    }
    return out.status;
  }

 protected:
  /// The controller's stages from the state (q, v) at time t (the measured
  /// one, or its prediction under a known delay).
  virtual void run_stages(double t, const Eigen::Ref<const Vector>& q,
                          const Eigen::Ref<const Vector>& v, const TaskReference& reference,
                          ControlOutput& out, StageClock& clock) noexcept = 0;

  /// The planner's update from the state the stages start from (timed as
  /// planning), then back to the linearisation stage.
  void plan(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
            const TaskReference& reference, StageClock& clock) noexcept {
    if (!planner_->enabled()) return;
    clock.begin(&StepTimings::planning);
    planner_->update(t, q, v, reference);
    clock.begin(&StepTimings::linearisation);
  }

  /// Every level's cost pulls toward the planner's plan (when it is on).
  void attach_plan(detail::Level& level) const noexcept {
    if (planner_->enabled()) level.set_plan(&planner_->targets());
  }

  /// The velocity the step starts from (ArmInterfaceSettings::
  /// velocity_source), size nv, rad/s: `v` itself, or the joint layer's
  /// velocity reference, anchored on `v` at the first step after
  /// construction or reset(), advanced by dt times the command the arm
  /// applied over the last period (a_arm_, also after a rejected step) and
  /// moved toward `v` by dt / kCommandVelocityTime of their gap. The
  /// arithmetic is the plants' own (v += dt a), and the gap is exactly zero
  /// when `v` is that reference, so on the kinematic plant without noise,
  /// told its delay, it equals the measured velocity bit for bit.
  Eigen::Ref<const Vector> start_velocity(const Eigen::Ref<const Vector>& v) noexcept {
    if (settings_.arm.velocity_source == VelocitySource::Measured) return v;
    if (have_v_cmd_) {
      v_cmd_ += settings_.dt * a_arm_;
      v_cmd_ += std::min(1.0, settings_.dt / kCommandVelocityTime) * (v - v_cmd_);
    } else {
      v_cmd_ = v;
    }
    have_v_cmd_ = true;
    return v_cmd_;
  }

  /// (q, v), size nv, predicted one period on under the pending command:
  /// the state when the command returned now starts to act (command_delay).
  void predict_over_delay(const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                          Vector& q_next, Vector& v_next) const noexcept {
    const double dt = settings_.dt;
    q_next.noalias() = q + dt * v + (0.5 * dt * dt) * pending_;
    v_next.noalias() = v + dt * pending_;
  }

  /// Validate the measured state. Returns false (and fills `out`) when it
  /// must be rejected.
  bool begin_step(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                  ControlOutput& out) noexcept {
    out.status = ControlStatus::Ok;
    out.reason = FallbackReason::None;
    out.qp_iterations = 0;
    out.high_status = out.low_status = QpStatus::NotSetup;
    const int nv = model_.nv();
    if (!accepts_step_time(t, t_last_, !have_time_) || q.size() != model_.nq() || v.size() != nv ||
        out.qddot.size() != nv || !q.allFinite() || !v.allFinite()) {
      if (out.qddot.size() == nv) out.qddot.setZero();
      if (out.qddot.size() == nv) a_applied_.setZero();  // what the arm gets
      out.status = ControlStatus::RejectedState;
      return false;
    }
    t_last_ = t;
    have_time_ = true;
    return true;
  }

  /// The first input's bounds at (q, v): viable in the tightened limits
  /// (a joint beyond them, by noise, is brought back). The state counts as
  /// out of limits (a StateOutOfLimits fallback) only beyond the robot's own.
  void bound_first_input(const Eigen::Ref<const Vector>& q,
                         const Eigen::Ref<const Vector>& v) noexcept {
    viable_acceleration_bounds(limits_, settings_.dt, q, v, a0_lb_, a0_ub_, dv_);
    keep_lb_ = a0_lb_;
    keep_ub_ = a0_ub_;
    state_viable_ = is_viable(model_.limits(), q, v, 1e-7);
  }

  /// VelocitySource::Command: the command's box (keep_lb_, keep_ub_) is
  /// also made viable for the measured state (q, v), size nv (with a delay,
  /// its prediction), for which the margins are made: per joint the
  /// intersection of the two boxes, or the measured state's own box where
  /// they do not meet. The levels keep the box of the state they plan from
  /// (a0_lb_, a0_ub_), so their QPs stay feasible by construction.
  void keep_measured_viable(const Eigen::Ref<const Vector>& q,
                            const Eigen::Ref<const Vector>& v) noexcept {
    viable_acceleration_bounds(limits_, settings_.dt, q, v, meas_lb_, meas_ub_, dv_);
    for (Eigen::Index i = 0; i < keep_lb_.size(); ++i) {
      const double lo = std::max(keep_lb_[i], meas_lb_[i]);
      const double hi = std::min(keep_ub_[i], meas_ub_[i]);
      if (lo <= hi) {
        keep_lb_[i] = lo;
        keep_ub_[i] = hi;
      } else {
        keep_lb_[i] = meas_lb_[i];
        keep_ub_[i] = meas_ub_[i];
      }
    }
    state_viable_ = state_viable_ && is_viable(model_.limits(), q, v, 1e-7);
  }

  /// Apply `a0` (first input of a solved level), or brake on failure; the
  /// result is always projected into the viable bounds.
  void finish_step(const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                   const Eigen::Ref<const Vector>& a0, FallbackReason failure,
                   ControlOutput& out) noexcept {
    if (failure == FallbackReason::None && !a0.allFinite())
      failure = FallbackReason::NonFiniteCommand;
    if (failure == FallbackReason::None && !state_viable_)
      failure = FallbackReason::StateOutOfLimits;
    if (failure == FallbackReason::None || failure == FallbackReason::StateOutOfLimits) {
      if (a0.allFinite()) {
        out.qddot = a0.cwiseMax(keep_lb_).cwiseMin(keep_ub_);
      } else {
        brake(q, v, out);
      }
    } else {
      brake(q, v, out);
      reset_levels();
    }
    if (failure != FallbackReason::None) {
      out.status = ControlStatus::Fallback;
      out.reason = failure;
    }
    // a_{-1} of the next step's acceleration-change penalty: what was
    // applied, fallbacks included (the arm does not know why).
    a_applied_ = out.qddot;
  }

  /// The braking command (inside the command's box, keep_lb_, keep_ub_).
  void brake(const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
             ControlOutput& out) noexcept {
    braking_acceleration(limits_, settings_.dt, q, v, out.qddot, dv_);
    out.qddot = out.qddot.cwiseMax(keep_lb_).cwiseMin(keep_ub_);
  }

  /// Drop the levels' warm starts (after a failed solve).
  virtual void reset_levels() noexcept = 0;

  // --- The time budget (DeadlineSettings; docs/performance.md, "Execution
  // model"). With DeadlineSettings::degrade, a part is begun only when
  // the time spent so far plus its expected cost fits in the budget, and a
  // QP that reaches the budget's end (less the command's cost) stops
  // there: deterministic while no step degrades. Without it nothing here
  // changes a step (keep_us_ 0); misses are counted either way.

  /// A part's expected cost (us): a running mean m and mean absolute
  /// deviation d of its measured times, value m + 4 d. A sample beyond m +
  /// 8 d counts as m + 8 d, so one step the machine preempted does not
  /// make the next ones degrade, while a lasting change moves m and d
  /// within some tens of steps.
  struct PartCost {
    double mean = 0.0, dev = 0.0;
    bool seen = false;
    double value() const noexcept { return mean + 4.0 * dev; }
    void add(double us) noexcept {
      if (!seen) {
        mean = us;
        dev = 0.5 * us;
        seen = true;
        return;
      }
      const double x = std::min(us, mean + 8.0 * dev);
      mean += kCostRate * (x - mean);
      dev += kCostRate * (std::abs(x - mean) - dev);
    }
  };
  /// The weight of one new sample in PartCost.
  static constexpr double kCostRate = 0.05;

  /// Whether `cost` more still fits in the step's budget. A part left out
  /// is not measured, so its expected cost decays (by kCostRate) each time
  /// it is: one slow sample (a cold first step, a preempted one) does not
  /// keep it out for good, it is tried again within some tens of steps.
  bool fits(PartCost& cost, const StageClock& clock) const noexcept {
    if (keep_us_ <= 0 || clock.elapsed() + cost.value() <= keep_us_) return true;
    cost.mean *= 1.0 - kCostRate;
    cost.dev *= 1.0 - kCostRate;
    return false;
  }
  static void remember(PartCost& cost, double us) noexcept { cost.add(us); }
  /// The time every QP of this step must end by: the budget's end less the
  /// command's cost (time_point::max() without a budget).
  std::chrono::steady_clock::time_point qp_deadline(const StageClock& clock) const noexcept {
    if (keep_us_ <= 0) return std::chrono::steady_clock::time_point::max();
    return clock.after(keep_us_ - cost_command_.value());
  }
  /// Whether a level's solve that ended MaxIterations ran out of time.
  bool out_of_time(const StageClock& clock) const noexcept {
    return keep_us_ > 0 && clock.elapsed() + cost_command_.value() >= keep_us_;
  }
  /// The solution whose first input this step applies (n = N nv of its
  /// level, rad/s^2): the plan a later step degraded to LastPlan follows.
  void keep_plan(const Vector& a, int N) noexcept {
    const int n = N * model_.nv();
    last_plan_.head(n) = a.head(n);
    last_plan_N_ = N;
    last_plan_age_ = 0;
    have_last_plan_ = true;
  }
  /// DeadlineAction::LastPlan: the last kept plan's input for this period
  /// (its last input once the plan is used up), or braking without one;
  /// projected into the viable bounds like every command.
  void finish_last_plan(const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                        ControlOutput& out) noexcept {
    const int nv = model_.nv();
    if (have_last_plan_) {
      const long i = std::min<long>(last_plan_age_, last_plan_N_ - 1);
      finish_step(q, v, last_plan_.segment(i * nv, nv), FallbackReason::None, out);
    } else {
      brake(q, v, out);
      a_applied_ = out.qddot;
    }
    degrade(DeadlineAction::LastPlan, out);
  }
  /// Report a degraded step (unless it is already a fallback).
  static void degrade(DeadlineAction action, ControlOutput& out) noexcept {
    if (out.status != ControlStatus::Ok) return;
    out.status = ControlStatus::Degraded;
    out.deadline = action;
  }

  double budget_us_ = 0.0;  // DeadlineSettings::budget dt, us; 0: none
  double keep_us_ = 0.0;    // the budget the step keeps (DeadlineSettings::degrade), us; 0: none
  // Expected costs: the levels (from the first stage to the command), the
  // low level's stage, the command stage, the planner's slice.
  PartCost cost_levels_, cost_low_, cost_command_, cost_slice_;
  Vector last_plan_;        // N_max nv: the kept plan (keep_plan)
  int last_plan_N_ = 1;     // its steps
  long last_plan_age_ = 0;  // periods since it was kept
  bool have_last_plan_ = false;

  const RobotModel model_;  // shares the constant model (cheap copy)
  JointLimits limits_;      // the robot's, tightened by the margins (controller_limits)
  double dv_ = 0.0;         // velocity margin, rad/s: the braking curve's uncertainty
  KinematicsData kin_;
  Vector a0_lb_, a0_ub_;      // nv, rad/s^2: the first input's viable box at the planned-from state
  Vector keep_lb_, keep_ub_;  // nv, rad/s^2: the command's box (a0's, and the measured state's)
  Vector meas_lb_, meas_ub_;  // nv, rad/s^2: the measured state's box (VelocitySource::Command)
  Vector q_meas_, v_meas_;    // nv: the measured state predicted over the delay
  Vector a_applied_;          // nv: acceleration applied over the last period, rad/s^2
  Vector pending_;  // nv: the last command returned (acting over the next period if delayed)
  Vector q_pred_, v_pred_;  // nv: the state predicted over the delay
  Vector v_cmd_;            // nv: VelocitySource::Command's velocity at the step's t, rad/s
  Vector a_arm_;  // nv: the command the arm applies over the period after the last step, rad/s^2
  bool have_v_cmd_ = false;
  bool state_viable_ = true;
  double t_last_ = 0.0;     // s: the last accepted step's time (accepts_step_time)
  bool have_time_ = false;  // a step was accepted since construction or reset()
  std::unique_ptr<detail::Planner> planner_;  // off unless planner_horizon > 0
};

/// Solve one level, adding its iterations to `iterations`. Every level's QP
/// is feasible by construction (the braking rollout meets the joint rows,
/// the priority targets the priority rows), so Infeasible or NumericalError
/// come from the hot start: a working set carried over from the last period
/// that has become degenerate (near a singularity, out of reach). Those get
/// one cold solve of the same QP; what it returns is the answer.
QpStatus solve_level(detail::Level& level, int& iterations) noexcept {
  QpStatus st = level.solve();
  iterations += level.iterations();
  if (st == QpStatus::NumericalError || st == QpStatus::Infeasible) {
    level.reset();
    st = level.solve();
    iterations += level.iterations();
  }
  return st;
}

/// The model fixed at the measured state along the whole horizon.
void fill_fixed_model(detail::Horizon& h, const KinematicsData& kin) {
  for (int k = 0; k < h.N; ++k) {
    h.J[k] = kin.J;
    h.Jdot[k] = kin.Jdot;
  }
}

void init_prediction(Prediction& p, int nv, int N) {
  p.q = Matrix::Zero(nv, N + 1);
  p.qdot = Matrix::Zero(nv, N + 1);
  p.qddot = Matrix::Zero(nv, N);
}

/// hmpc and hqp: the high level on the high-priority rows with the model at
/// the measured state; the low level on the secondary rows under the
/// priority rows, with the model re-linearised along the nominal trajectory
/// (hqp: N = 1, where the nominal trajectory is the measured state alone).
class HierarchicalController final : public ControllerBase {
 public:
  HierarchicalController(ControllerKind kind, const RobotModel& model, const ControllerSettings& s,
                         const QpSolverFactory& backend)
      : ControllerBase(model, s),
        kind_(kind),
        high_(model, s, kind == ControllerKind::Hqp ? 1 : s.N_h, detail::LevelRole::High, false,
              backend),
        low_(model, s, kind == ControllerKind::Hqp ? 1 : s.N_l, detail::LevelRole::Low, true,
             backend),
        refine_(kind == ControllerKind::Hmpc && (s.hierarchy.mode == HierarchyMode::ShiftedPlan ||
                                                 s.hierarchy.mode == HierarchyMode::Refined)
                    ? std::make_unique<detail::Level>(model, s, s.N_l, detail::LevelRole::High,
                                                      false, backend)
                    : nullptr),
        high_horizon_(high_.N(), model.nv(), false),
        horizon_(low_.N(), model.nv(), true),
        nominal_kin_(model) {
    const int nv = model.nv();
    a_star_ = Vector::Zero(low_.N() * nv);
    e_star_ = Vector::Zero(6 * low_.N());
    init_prediction(high_pred_, nv, high_.N());
    init_prediction(low_pred_, nv, low_.N());
    init_prediction(plan_pred_, nv, low_.N());
    plan_ = Vector::Zero(low_.N() * nv);
    attach_plan(high_);
    attach_plan(low_);
    if (refine_) attach_plan(*refine_);
  }

  const char* name() const override { return to_string(kind_); }
  const Prediction& high_prediction() const override { return *nominal_; }
  const Prediction& prediction() const override { return low_pred_; }
  void reset_levels() noexcept override {
    high_.reset();
    low_.reset();
    if (refine_) refine_->reset();
    have_plan_ = false;
  }

  void run_stages(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                  const TaskReference& reference, ControlOutput& out,
                  StageClock& clock) noexcept override {
    compute_kinematics(model_, kin_, q, v);

    // 1. The nominal trajectory.
    clock.begin(&StepTimings::nominal);
    // The levels would not fit in the budget: the last plan's command.
    if (!fits(cost_levels_, clock)) return finish_last_plan(q, v, out);
    const double levels_begin = clock.elapsed();
    const auto deadline = qp_deadline(clock);
    for (detail::Level* l : {&high_, &low_, refine_.get()})
      if (l) l->set_deadline(deadline);
    const bool high_only = settings_.hierarchy.mode == HierarchyMode::HighLevelOnly;
    const bool from_plan =
        refine_ && settings_.hierarchy.mode == HierarchyMode::ShiftedPlan && have_plan_;
    have_plan_ = false;
    nominal_ = from_plan ? &plan_pred_ : &high_pred_;
    if (from_plan) {
      shift_plan(q, v);
    } else {
      if (!solve_high(t, q, v, reference, out, clock)) return;
      if (high_only) {
        finish_step(q, v, high_.solution().head(model_.nv()), FallbackReason::None, out);
        keep_plan(high_.solution(), high_.N());
        return;
      }
    }

    // 2. The model along it (Algorithm 1, lines 5-7; step 0 is the measured
    // state) and the low level's prediction.
    clock.begin(&StepTimings::linearisation);
    linearise(v);

    // 3. The priority targets e*.
    clock.begin(&StepTimings::priority);
    if (!priority_targets(t, q, v, reference, from_plan, out, clock)) return;

    // 4. The low level, if it fits in the budget.
    const int nv = model_.nv();
    const Vector& a_keep = from_plan ? a_star_ : high_.solution();
    if (!fits(cost_low_, clock)) {
      clock.begin(&StepTimings::command);
      finish_step(q, v, a_star_.head(nv), FallbackReason::None, out);
      keep_plan(a_star_, low_.N());
      return degrade(DeadlineAction::SkippedLowLevel, out);
    }
    clock.begin(&StepTimings::low_level);
    const double low_begin = clock.elapsed();
    if (refine_)
      low_.build_cost_on(*refine_, horizon_, a_applied_);
    else
      low_.build_cost(horizon_, a_applied_);
    out.low_status = solve_level(low_, out.qp_iterations);
    remember(cost_low_, clock.elapsed() - low_begin);

    // 5. The command.
    clock.begin(&StepTimings::command);
    const double command_begin = clock.elapsed();
    if (out.low_status == QpStatus::MaxIterations && out_of_time(clock)) {
      // The low level stopped at the budget's end: the high-priority answer.
      finish_step(q, v, a_star_.head(nv), FallbackReason::None, out);
      keep_plan(a_star_, low_.N());
      low_.reset();
      return degrade(DeadlineAction::SkippedLowLevel, out);
    }
    if (out.low_status != QpStatus::Solved) {
      // The high-priority answer's first input is a valid command (the high
      // level's; on a shifted plan, a*'s): keep the primary task, report
      // the fallback.
      finish_step(q, v, a_keep.head(nv), FallbackReason::None, out);
      out.status = ControlStatus::Fallback;
      out.reason = reason_of(out.low_status);
      low_.reset();
    } else {
      low_pred_.q.col(0) = q;
      low_pred_.qdot.col(0) = v;
      detail::rollout(settings_.dt, low_.solution(), low_pred_.q, low_pred_.qdot, low_pred_.qddot);
      finish_step(q, v, low_.solution().head(nv), FallbackReason::None, out);
      keep_plan(low_.solution(), low_.N());
    }
    remember(cost_command_, clock.elapsed() - command_begin);
    remember(cost_levels_, clock.elapsed() - levels_begin);
  }

 private:
  /// Stage 1 of Algorithm 1: the high level with the model fixed at the
  /// measured state, solved and rolled out into high_pred_ (the nominal
  /// trajectory). On failure the step ends braking (false).
  bool solve_high(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                  const TaskReference& reference, ControlOutput& out,
                  const StageClock& clock) noexcept {
    fill_fixed_model(high_horizon_, kin_);
    detail::build_prediction(high_horizon_, settings_.dt, v, kin_.p);
    high_.build(high_horizon_, t, q, v, kin_.R, reference, a0_lb_, a0_ub_, a_applied_);
    out.high_status = solve_level(high_, out.qp_iterations);
    if (out.high_status == QpStatus::MaxIterations && out_of_time(clock)) {
      finish_last_plan(q, v, out);  // it stopped at the budget's end
      return false;
    }
    if (out.high_status != QpStatus::Solved) {
      finish_step(q, v, high_.solution().head(model_.nv()), reason_of(out.high_status), out);
      return false;
    }
    high_pred_.q.col(0) = q;
    high_pred_.qdot.col(0) = v;
    detail::rollout(settings_.dt, high_.solution(), high_pred_.q, high_pred_.qdot,
                    high_pred_.qddot);
    return true;
  }

  /// Stage 1 with HierarchyMode::ShiftedPlan: the refinement's plan of the last
  /// period shifted by one step (its last input held), rolled out from the
  /// measured state into plan_pred_.
  void shift_plan(const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v) noexcept {
    const int nv = model_.nv(), nl = refine_->N();
    const Vector& prev = refine_->solution();
    plan_.head((nl - 1) * nv) = prev.segment(nv, (nl - 1) * nv);
    plan_.tail(nv) = prev.tail(nv);
    plan_pred_.q.col(0) = q;
    plan_pred_.qdot.col(0) = v;
    detail::rollout(settings_.dt, plan_, plan_pred_.q, plan_pred_.qdot, plan_pred_.qddot);
  }

  /// Stage 2: J_k, Jdot_k at the nominal (q_k, qdot_k), k = 1..N_l - 1, the
  /// measured state's at k = 0; the prediction that the refinement and the
  /// low level share.
  void linearise(const Eigen::Ref<const Vector>& v) noexcept {
    horizon_.J[0] = kin_.J;
    horizon_.Jdot[0] = kin_.Jdot;
    for (int k = 1; k < horizon_.N; ++k) {
      compute_kinematics(model_, nominal_kin_, nominal_->q.col(k), nominal_->qdot.col(k));
      horizon_.J[k] = nominal_kin_.J;
      horizon_.Jdot[k] = nominal_kin_.Jdot;
    }
    detail::build_prediction(horizon_, settings_.dt, v, kin_.p);
  }

  /// Stage 3: a*, the high-priority answer in the low level's model (the
  /// refinement, else the high level's), and e*, its predicted errors, as
  /// the bounds of the low level's priority rows (feasible by construction).
  /// false when the step ended braking.
  bool priority_targets(double t, const Eigen::Ref<const Vector>& q,
                        const Eigen::Ref<const Vector>& v, const TaskReference& reference,
                        bool from_plan, ControlOutput& out, const StageClock& clock) noexcept {
    const int n_low = low_.N() * model_.nv();
    if (!from_plan) a_star_ = high_.solution().head(n_low);
    if (refine_) {
      refine_->build(horizon_, t, q, v, kin_.R, reference, a0_lb_, a0_ub_, a_applied_);
      const QpStatus rs = solve_level(*refine_, out.qp_iterations);
      if (rs == QpStatus::MaxIterations && out_of_time(clock)) {
        finish_last_plan(q, v, out);  // it stopped at the budget's end
        return false;
      }
      if (rs == QpStatus::Solved) {
        a_star_ = refine_->solution();
        have_plan_ = true;
        if (from_plan) out.high_status = rs;
      } else if (from_plan) {
        // No refined answer and no high level yet this period: the high
        // level with the fixed model gives a*.
        if (!solve_high(t, q, v, reference, out, clock)) return false;
        a_star_ = high_.solution().head(n_low);
      }
    }
    low_.build_constraints(horizon_, q, v, a0_lb_, a0_ub_);
    if (refine_)
      low_.take_targets(*refine_, reference);
    else
      low_.build_targets(horizon_, t, reference, kin_.R);
    low_.pose_errors(horizon_, a_star_, e_star_);
    low_.set_priority(horizon_, e_star_);
    return true;
  }

  ControllerKind kind_;
  detail::Level high_, low_;
  std::unique_ptr<detail::Level> refine_;  // hmpc with ShiftedPlan or Refined only
  detail::Horizon high_horizon_;           // the high level's fixed model
  detail::Horizon horizon_;                // along the nominal: refinement and low level
  KinematicsData nominal_kin_;
  Vector a_star_, e_star_;  // N_l nv, 6 N_l: the priority targets
  Prediction high_pred_, low_pred_;
  // ShiftedPlan: the shifted plan (N_l nv) and its rollout.
  Vector plan_;
  Prediction plan_pred_;
  bool have_plan_ = false;                   // refine_'s solution is this period's plan
  const Prediction* nominal_ = &high_pred_;  // what the low level was linearised along
};

/// mpc: one QP, all directions weighted, model fixed at the measured state.
class WeightedMpcController final : public ControllerBase {
 public:
  WeightedMpcController(const RobotModel& model, const ControllerSettings& s,
                        const QpSolverFactory& backend)
      : ControllerBase(model, s),
        level_(model, s, s.N_h, detail::LevelRole::Weighted, false, backend),
        horizon_(level_.N(), model.nv(), false) {
    init_prediction(pred_, model.nv(), level_.N());
    attach_plan(level_);
  }
  const char* name() const override { return "mpc"; }
  const Prediction& high_prediction() const override { return pred_; }
  const Prediction& prediction() const override { return pred_; }
  void reset_levels() noexcept override { level_.reset(); }

  void run_stages(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                  const TaskReference& reference, ControlOutput& out,
                  StageClock& clock) noexcept override {
    compute_kinematics(model_, kin_, q, v);
    // The level would not fit in the budget: the last plan's command.
    if (!fits(cost_levels_, clock)) {
      clock.begin(&StepTimings::command);
      return finish_last_plan(q, v, out);
    }
    const double levels_begin = clock.elapsed();
    level_.set_deadline(qp_deadline(clock));
    fill_fixed_model(horizon_, kin_);
    detail::build_prediction(horizon_, settings_.dt, v, kin_.p);
    clock.begin(&StepTimings::nominal);
    level_.build(horizon_, t, q, v, kin_.R, reference, a0_lb_, a0_ub_, a_applied_);
    out.high_status = solve_level(level_, out.qp_iterations);
    clock.begin(&StepTimings::command);
    const double command_begin = clock.elapsed();
    if (out.high_status == QpStatus::MaxIterations && out_of_time(clock)) {
      level_.reset();
      return finish_last_plan(q, v, out);  // it stopped at the budget's end
    }
    if (out.high_status == QpStatus::Solved) {
      pred_.q.col(0) = q;
      pred_.qdot.col(0) = v;
      detail::rollout(settings_.dt, level_.solution(), pred_.q, pred_.qdot, pred_.qddot);
    }
    finish_step(q, v, level_.solution().head(model_.nv()), reason_of(out.high_status), out);
    if (out.high_status == QpStatus::Solved) keep_plan(level_.solution(), level_.N());
    remember(cost_command_, clock.elapsed() - command_begin);
    remember(cost_levels_, clock.elapsed() - levels_begin);
  }

 private:
  detail::Level level_;
  detail::Horizon horizon_;
  Prediction pred_;
};

}  // namespace

std::unique_ptr<Controller> make_controller(ControllerKind kind, const RobotModel& model,
                                            const ControllerSettings& settings, QpBackend backend) {
  return make_controller(kind, model, settings,
                         QpSolverFactory([backend] { return make_qp_solver(backend); }));
}

std::unique_ptr<Controller> make_controller(ControllerKind kind, const RobotModel& model,
                                            const ControllerSettings& settings,
                                            const QpSolverFactory& backend) {
  switch (kind) {
    case ControllerKind::Hmpc:
    case ControllerKind::Hqp:
      return std::make_unique<HierarchicalController>(kind, model, settings, backend);
    case ControllerKind::Mpc:
      if (settings.hierarchy.mode == HierarchyMode::HighLevelOnly)
        throw std::invalid_argument(
            "hierarchy_mode high_level_only needs a hierarchy: mpc has a single level");
      return std::make_unique<WeightedMpcController>(model, settings, backend);
  }
  throw std::invalid_argument("make_controller: unknown controller kind");
}

}  // namespace hmpc
