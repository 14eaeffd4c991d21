#include "planner.hpp"

#include <algorithm>
#include <cmath>

#include "hmpc/planning/viability.hpp"

namespace hmpc::detail {

Planner::Planner(const RobotModel& model, const JointLimits& limits,
                 const ControllerSettings& settings, int N_max)
    : model_(model), limits_(limits), dt_(settings.dt), planner_(settings.planner) {
  const int nv = model.nv();
  targets_.q = Matrix::Zero(nv, N_max);
  targets_.v = Matrix::Zero(nv, N_max);
  enabled_ = settings.planner.horizon > 0.0;
  if (!enabled_) return;
  step_ = settings.planner.dt;
  knots_ = static_cast<int>(std::lround(settings.planner.horizon / step_)) + 1;
  optimizer_.max_iterations = settings.planner.iterations;
  optimizer_.acceleration_weight = settings.planner.acceleration_weight;
  guess_ = Matrix::Zero(nv, knots_);
  workspace_ = std::make_unique<PlanWorkspace>(model_, knots_);
  plan_.q = Matrix::Zero(nv, knots_);
  plan_.v = Matrix::Zero(nv, knots_);
  plan_.a = Matrix::Zero(nv, knots_);
  old_plan_ = plan_;
  next_plan_ = plan_;
  q_old_ = Vector::Zero(nv);
  v_old_ = Vector::Zero(nv);
  if (planner_.mode == PlannerMode::Sliced)
    latency_ = std::max(1, static_cast<int>(std::lround(planner_.period / dt_)));
  start_.q0 = Vector::Zero(nv);
  start_.v0 = Vector::Zero(nv);
  start_.a_guess = &guess_;
  start_.secondary_weight = settings.planner.secondary_weight;
  // The limit margin's band: a depth of limit_margin_tolerance costs
  // planner_margin_weight.
  if (settings.limit_margin.fraction > 0.0) {
    limit_margin_band(limits_, settings.limit_margin.fraction, start_.band_lo, start_.band_hi);
    start_.band_weight = settings.planner.margin_weight /
                         (settings.limit_margin.tolerance * settings.limit_margin.tolerance);
  }
}

void Planner::reset() noexcept {
  have_plan_ = false;
  have_old_ = false;
  targets_.valid = false;
  if (workspace_) workspace_->interrupt();
  scheduled_ = begun_ = failed_ = false;
  first_plan_ = true;
}

void Planner::update(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                     const TaskReference& reference) noexcept {
  if (!enabled_) return;
  const double dt = dt_;
  if (planner_.mode == PlannerMode::InStep) {
    const bool due =
        !have_plan_ || t < t_plan_ - 0.5 * dt || t - t_plan_ >= planner_.period - 0.5 * dt;
    if (due) {
      start_.q0 = q.cwiseMax(limits_.q_min).cwiseMin(limits_.q_max);
      start_.v0 = v.cwiseMax(-limits_.v_max).cwiseMin(limits_.v_max);
      ++replannings_;
      try {
        replan(t, reference);
      } catch (...) {  // a reference whose phase cannot be looked up
        have_plan_ = false;
        targets_.valid = false;
        return;
      }
    }
    sample(t);
    return;
  }
  // Sliced. The first call, or a time before the last handover (a new time
  // base after reset()): a new schedule, nothing handed over.
  bool schedule = !scheduled_ || t < t_next_ - latency_ * dt - 0.5 * dt;
  if (schedule) {
    workspace_->interrupt();
  } else if (t >= t_next_ - 0.5 * dt) {
    // The replanning's time has come: handed over whole, finished or not.
    if (workspace_->active()) {
      workspace_->interrupt();
      ++truncated_;
    }
    if (begun_ && !failed_) {
      install(t_start_, t_next_);
    } else {
      have_plan_ = false;  // nothing was planned: no pull, as after a failure
      have_old_ = false;
    }
    schedule = true;
  }
  if (schedule) {
    begun_ = failed_ = false;
    begin_from(t, q, v);
    t_next_ = t + latency_ * dt;
    scheduled_ = true;
  }
  sample(t);
}

void Planner::work(const TaskReference& reference) noexcept {
  if (!enabled_ || planner_.mode != PlannerMode::Sliced || !scheduled_ || failed_) return;
  long budget = planner_.slice_work;
  if (!begun_) {
    begun_ = true;
    ++replannings_;
    shift_guess(t_start_);
    start_.t0 = t_start_;
    try {
      workspace_->begin(reference, limits_, step_, optimizer_, start_, next_plan_);
    } catch (...) {  // a reference whose phase cannot be looked up
      failed_ = true;
      return;
    }
    --budget;
  }
  if (budget > 0) workspace_->advance(budget);
}

void Planner::begin_from(double t, const Eigen::Ref<const Vector>& q,
                         const Eigen::Ref<const Vector>& v) {
  t_start_ = t;
  start_.q0 = q;
  start_.v0 = v;
  if (planner_.start == PlanStartMode::Prediction && have_plan_) {
    // The plan in effect at the handover: the blend to it is over by then.
    t_start_ = t + latency_ * dt_;
    target_at(t_start_, t_start_, start_.q0, start_.v0);
  }
  start_.q0 = start_.q0.cwiseMax(limits_.q_min).cwiseMin(limits_.q_max);
  start_.v0 = start_.v0.cwiseMax(-limits_.v_max).cwiseMin(limits_.v_max);
}

void Planner::shift_guess(double t) {
  const int K = knots_ - 1;
  // The last plan's accelerations at the new knots (piecewise constant; an
  // exact shift when the shift is a multiple of planner_dt).
  guess_.setZero();
  if (have_plan_)
    for (int i = 0; i < K; ++i) {
      const double s = t + i * step_ - t_plan_;
      // The knot index in double, checked before it becomes an int.
      const double j = std::floor(s / step_ + 1e-9);
      if (j >= 0 && j < K) guess_.col(i) = plan_.a.col(static_cast<Eigen::Index>(j));
    }
}

void Planner::replan(double t, const TaskReference& reference) {
  shift_guess(t);
  start_.t0 = t;
  plan_from(model_, reference, limits_, step_, optimizer_, start_, *workspace_, next_plan_);
  install(t, t);
}

void Planner::install(double t0, double t) {
  const int K = knots_ - 1;
  // The pull's weight in effect now (the old plan's ramp, 0 without one).
  const double from = have_plan_ ? weight_at(t) : 0.0;
  // The last plan, which the targets leave over planner_period.
  std::swap(plan_, old_plan_);
  std::swap(plan_, next_plan_);
  t_old_ = t_plan_;
  have_old_ = have_plan_;
  t_plan_ = t0;
  t_switch_ = t;
  have_plan_ = plan_.q.allFinite() && plan_.v.allFinite() && plan_.a.allFinite();
  // How well the plan keeps the task: its mean cost per knot c (1: an
  // error of the completion tolerances, PlanSettings' scales, at every
  // knot). A plan that cannot keep it (out of reach, past a singularity)
  // is not worth pulling toward: the weight falls as 1 / c^2 beyond it.
  const double c = plan_.info.cost / K;
  weight_from_ = from;
  weight_to_ = c <= 1.0 ? 1.0 : 1.0 / (c * c);
  if (first_plan_) weight_from_ = weight_to_;
  first_plan_ = first_plan_ && !have_plan_;
}

double Planner::progress(double t) const {
  return std::clamp((t - t_switch_) / planner_.period, 0.0, 1.0);
}

double Planner::weight_at(double t) const {
  return weight_from_ + progress(t) * (weight_to_ - weight_from_);
}

bool Planner::target_at(double t, double t_sample, Eigen::Ref<Vector> q, Eigen::Ref<Vector> v) {
  if (!have_plan_) return false;
  // From the last plan to the new one over planner_period, along a
  // smoothstep (no jump, and no kink at either end): the targets do not
  // jump where the new plan, starting from the state, differs from the
  // last one.
  const double u = have_old_ ? progress(t) : 1.0;
  const double s = u * u * (3.0 - 2.0 * u);
  at(plan_, t_plan_, t_sample, q, v);
  if (s < 1.0) {
    at(old_plan_, t_old_, t_sample, q_old_, v_old_);
    q = s * q + (1.0 - s) * q_old_;
    v = s * v + (1.0 - s) * v_old_;
  }
  return true;
}

void Planner::sample(double t) {
  if (!have_plan_) {
    targets_.valid = false;
    targets_.weight = 0.0;
    return;
  }
  targets_.weight = weight_at(t);
  for (Eigen::Index k = 1; k <= targets_.q.cols(); ++k)
    target_at(t, t + static_cast<double>(k) * dt_, targets_.q.col(k - 1), targets_.v.col(k - 1));
  targets_.valid = true;
}

void Planner::at(const TrajectoryPlan& plan, double t0, double t, Eigen::Ref<Vector> q,
                 Eigen::Ref<Vector> v) const {
  const int K = knots_ - 1;
  const double s = std::max(0.0, t - t0);
  // The knot index in double, checked before it becomes an int (NaN and a
  // time far past the plan give its last knot).
  const double knot = std::floor(s / step_ + 1e-9);
  if (!(knot < K)) {
    q = plan.q.col(K);
    v = plan.v.col(K);
    return;
  }
  const int i = static_cast<int>(knot);
  const double r = s - i * step_;
  q = plan.q.col(i) + r * plan.v.col(i) + (0.5 * r * r) * plan.a.col(i);
  v = plan.v.col(i) + r * plan.a.col(i);
}

}  // namespace hmpc::detail
