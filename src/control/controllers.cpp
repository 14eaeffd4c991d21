// The three controllers: hmpc (Algorithm 1), mpc (weighted), hqp (horizon 1).
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "hmpc/control/controller.hpp"
#include "hmpc/control/safety.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "level_qp.hpp"

namespace hmpc {

const char* to_string(ControlStatus s) {
  switch (s) {
    case ControlStatus::Ok:
      return "ok";
    case ControlStatus::Fallback:
      return "fallback";
    case ControlStatus::RejectedState:
      return "rejected_state";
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

/// What every controller shares: the model, a kinematics workspace, the
/// viable bounds of the first input, the safety net of the command.
class ControllerBase : public Controller {
 public:
  ControllerBase(const RobotModel& model, const ControllerSettings& settings)
      : model_(model), kin_(model) {
    settings.validate();
    settings_ = settings;
    const int nv = model.nv();
    a0_lb_ = Vector::Zero(nv);
    a0_ub_ = Vector::Zero(nv);
    a_applied_ = Vector::Zero(nv);
  }

  /// Forget the warm starts and the last applied acceleration (the
  /// acceleration-change penalty then starts from rest).
  void reset() noexcept final {
    a_applied_.setZero();
    reset_levels();
  }

 protected:
  /// Validate the measured state and compute the first-input bounds.
  /// Returns false (and fills `out`) when the state must be rejected.
  bool begin_step(const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                  ControlOutput& out) noexcept {
    out.status = ControlStatus::Ok;
    out.reason = FallbackReason::None;
    out.qp_iterations = 0;
    out.high_status = out.low_status = QpStatus::NotSetup;
    const int nv = model_.nv();
    if (q.size() != model_.nq() || v.size() != nv || out.qddot.size() != nv || !q.allFinite() ||
        !v.allFinite()) {
      if (out.qddot.size() == nv) out.qddot.setZero();
      if (out.qddot.size() == nv) a_applied_.setZero();  // what the arm gets
      out.status = ControlStatus::RejectedState;
      return false;
    }
    viable_acceleration_bounds(model_.limits(), settings_.dt, q, v, a0_lb_, a0_ub_);
    state_viable_ = is_viable(model_.limits(), q, v, 1e-7);
    return true;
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
        out.qddot = a0.cwiseMax(a0_lb_).cwiseMin(a0_ub_);
      } else {
        braking_acceleration(model_.limits(), settings_.dt, q, v, out.qddot);
      }
    } else {
      braking_acceleration(model_.limits(), settings_.dt, q, v, out.qddot);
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

  /// Drop the levels' warm starts (after a failed solve).
  virtual void reset_levels() noexcept = 0;

  const RobotModel model_;  // shares the constant model (cheap copy)
  KinematicsData kin_;
  Vector a0_lb_, a0_ub_;
  Vector a_applied_;  // nv: acceleration applied over the last period, rad/s^2
  bool state_viable_ = true;
};

/// Solve one level, adding its iterations to `iterations`. Every level's QP
/// is feasible by construction (the braking rollout meets the joint rows,
/// a_high_for_low_ the priority rows), so Infeasible or NumericalError come
/// from the hot start: a working set carried over from the last period that
/// has become degenerate (near a singularity, out of reach). Those get one
/// cold solve of the same QP; what it returns is the answer.
QpStatus solve_level(detail::LevelQp& level, int& iterations) noexcept {
  QpStatus st = level.solve();
  iterations += level.iterations();
  if (st == QpStatus::NumericalError || st == QpStatus::Infeasible) {
    level.reset();
    st = level.solve();
    iterations += level.iterations();
  }
  return st;
}

void fill_fixed_model(detail::LevelQp& level, const KinematicsData& kin) {
  for (int k = 0; k < level.N(); ++k) {
    level.J(k) = kin.J;
    level.Jdot(k) = kin.Jdot;
  }
}

void init_prediction(Prediction& p, int nv, int N) {
  p.q = Matrix::Zero(nv, N + 1);
  p.qdot = Matrix::Zero(nv, N + 1);
  p.qddot = Matrix::Zero(nv, N);
}

/// hmpc and hqp: high level on the high-priority rows with the model at the
/// current state; low level on the secondary rows under the priority rows,
/// with the model re-linearised along the high level's prediction (hmpc) or
/// at the current state (hqp, N = 1, where both coincide).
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
        refine_(kind == ControllerKind::Hmpc && s.refine_priority
                    ? std::make_unique<detail::LevelQp>(model, s, s.N_l, detail::LevelRole::High,
                                                        false, backend)
                    : nullptr),
        nominal_kin_(model) {
    const int nv = model.nv();
    a_high_for_low_ = Vector::Zero(low_.N() * nv);
    e_star_ = Vector::Zero(6 * low_.N());
    init_prediction(high_pred_, nv, high_.N());
    init_prediction(low_pred_, nv, low_.N());
    init_prediction(plan_pred_, nv, low_.N());
    plan_ = Vector::Zero(low_.N() * nv);
  }

  ControllerKind kind() const override { return kind_; }
  const Prediction& high_prediction() const override { return *traj_; }
  const Prediction& prediction() const override { return low_pred_; }
  void reset_levels() noexcept override {
    high_.reset();
    low_.reset();
    if (refine_) refine_->reset();
    have_plan_ = false;
  }

  ControlStatus step(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                     const TaskReference& reference, ControlOutput& out) noexcept override {
    if (!begin_step(q, v, out)) return out.status;
    compute_kinematics(model_, kin_, q, v);

    // Where the model sequence comes from: the high level's prediction
    // (Algorithm 1), or the refinement's plan of the last period
    // (plan_from_previous), when there is one.
    const bool from_plan =
        refine_ && settings_.plan_from_previous && have_plan_ && !settings_.high_level_only;
    have_plan_ = false;
    traj_ = &high_pred_;
    if (from_plan) {
      // Shift by one period (the last input held), roll out from the
      // measured state.
      const int nv = model_.nv(), nl = refine_->N();
      const Vector& prev = refine_->solution();
      plan_.head((nl - 1) * nv) = prev.segment(nv, (nl - 1) * nv);
      plan_.tail(nv) = prev.tail(nv);
      plan_pred_.q.col(0) = q;
      plan_pred_.qdot.col(0) = v;
      refine_->rollout(plan_, plan_pred_.q, plan_pred_.qdot, plan_pred_.qddot);
      traj_ = &plan_pred_;
    } else {
      if (!solve_high(t, q, v, reference, out)) return out.status;
      if (settings_.high_level_only) {
        finish_step(q, v, high_.solution().head(model_.nv()), FallbackReason::None, out);
        return out.status;
      }
    }

    // Low level: J, Jdot along the predicted (q, qdot) (Algorithm 1, lines
    // 5-7); step 0 is the current state.
    const int nv = model_.nv();
    low_.J(0) = kin_.J;
    low_.Jdot(0) = kin_.Jdot;
    for (int k = 1; k < low_.N(); ++k) {
      if (kind_ == ControllerKind::Hmpc) {
        compute_kinematics(model_, nominal_kin_, traj_->q.col(k), traj_->qdot.col(k));
        low_.J(k) = nominal_kin_.J;
        low_.Jdot(k) = nominal_kin_.Jdot;
      } else {
        low_.J(k) = kin_.J;
        low_.Jdot(k) = kin_.Jdot;
      }
    }
    low_.set_previous_acceleration(a_applied_);
    // The priority rows' bounds: errors of a high-priority answer evaluated
    // in the low level's (better) model, so they are feasible by construction.
    if (!from_plan) a_high_for_low_ = high_.solution().head(low_.N() * nv);
    if (refine_) {
      // Re-solve the high-priority task in the time-varying model (its
      // solver warm-started from its own last working set). Its cost rows
      // are a subset of the low level's: the low level is built on it,
      // adding only the secondary rows.
      for (int k = 0; k < low_.N(); ++k) {
        refine_->J(k) = low_.J(k);
        refine_->Jdot(k) = low_.Jdot(k);
      }
      refine_->set_previous_acceleration(a_applied_);
      refine_->build(t, q, v, kin_.p, kin_.R, reference, a0_lb_, a0_ub_);
      low_.build_on(*refine_, t, q, v, kin_.R, reference, a0_lb_, a0_ub_);
      const QpStatus rs = solve_level(*refine_, out.qp_iterations);
      if (rs == QpStatus::Solved) {
        a_high_for_low_ = refine_->solution();
        have_plan_ = true;
        if (from_plan) out.high_status = rs;
      } else if (from_plan) {
        // No refined answer and no high level yet this period: the paper's
        // high level (fixed model) gives a*.
        if (!solve_high(t, q, v, reference, out)) return out.status;
        a_high_for_low_ = high_.solution().head(low_.N() * nv);
      }
    } else {
      low_.build(t, q, v, kin_.p, kin_.R, reference, a0_lb_, a0_ub_);
    }
    low_.pose_errors(a_high_for_low_, e_star_);
    low_.set_priority(e_star_, settings_.priority_mode, settings_.priority_tolerance);
    out.low_status = solve_level(low_, out.qp_iterations);
    if (out.low_status != QpStatus::Solved) {
      // The high-priority answer's first input is a valid command (the high
      // level's; with plan_from_previous, a*'s): keep the primary task,
      // report the fallback.
      const Vector& a_keep = from_plan ? a_high_for_low_ : high_.solution();
      finish_step(q, v, a_keep.head(nv), FallbackReason::None, out);
      out.status = ControlStatus::Fallback;
      out.reason = reason_of(out.low_status);
      low_.reset();
      return out.status;
    }
    low_pred_.q.col(0) = q;
    low_pred_.qdot.col(0) = v;
    low_.rollout(low_.solution(), low_pred_.q, low_pred_.qdot, low_pred_.qddot);
    finish_step(q, v, low_.solution().head(nv), FallbackReason::None, out);
    return out.status;
  }

 private:
  /// The paper's high level: fixed model, solved, rolled out into
  /// high_pred_. On failure the step ends braking (false).
  bool solve_high(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                  const TaskReference& reference, ControlOutput& out) noexcept {
    fill_fixed_model(high_, kin_);
    high_.set_previous_acceleration(a_applied_);
    high_.build(t, q, v, kin_.p, kin_.R, reference, a0_lb_, a0_ub_);
    out.high_status = solve_level(high_, out.qp_iterations);
    if (out.high_status != QpStatus::Solved) {
      finish_step(q, v, high_.solution().head(model_.nv()), reason_of(out.high_status), out);
      return false;
    }
    high_pred_.q.col(0) = q;
    high_pred_.qdot.col(0) = v;
    high_.rollout(high_.solution(), high_pred_.q, high_pred_.qdot, high_pred_.qddot);
    return true;
  }

  ControllerKind kind_;
  detail::LevelQp high_, low_;
  std::unique_ptr<detail::LevelQp> refine_;  // hmpc with refine_priority only
  KinematicsData nominal_kin_;
  Vector a_high_for_low_, e_star_;
  Prediction high_pred_, low_pred_;
  // plan_from_previous: the shifted plan (N_l nv) and its rollout.
  Vector plan_;
  Prediction plan_pred_;
  bool have_plan_ = false;                // refine_'s solution is this period's plan
  const Prediction* traj_ = &high_pred_;  // what the low level was linearised along
};

/// mpc: one QP, all directions weighted, model fixed at the current state.
class WeightedMpcController final : public ControllerBase {
 public:
  WeightedMpcController(const RobotModel& model, const ControllerSettings& s,
                        const QpSolverFactory& backend)
      : ControllerBase(model, s),
        level_(model, s, s.N_h, detail::LevelRole::Weighted, false, backend) {
    init_prediction(pred_, model.nv(), level_.N());
  }
  ControllerKind kind() const override { return ControllerKind::Mpc; }
  const Prediction& high_prediction() const override { return pred_; }
  const Prediction& prediction() const override { return pred_; }
  void reset_levels() noexcept override { level_.reset(); }

  ControlStatus step(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                     const TaskReference& reference, ControlOutput& out) noexcept override {
    if (!begin_step(q, v, out)) return out.status;
    compute_kinematics(model_, kin_, q, v);
    fill_fixed_model(level_, kin_);
    level_.set_previous_acceleration(a_applied_);
    level_.build(t, q, v, kin_.p, kin_.R, reference, a0_lb_, a0_ub_);
    out.high_status = solve_level(level_, out.qp_iterations);
    if (out.high_status == QpStatus::Solved) {
      pred_.q.col(0) = q;
      pred_.qdot.col(0) = v;
      level_.rollout(level_.solution(), pred_.q, pred_.qdot, pred_.qddot);
    }
    finish_step(q, v, level_.solution().head(model_.nv()), reason_of(out.high_status), out);
    return out.status;
  }

 private:
  detail::LevelQp level_;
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
      return std::make_unique<WeightedMpcController>(model, settings, backend);
  }
  throw std::invalid_argument("make_controller: unknown controller kind");
}

}  // namespace hmpc
