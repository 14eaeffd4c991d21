#include "planner.hpp"

#include <algorithm>
#include <cmath>

#include "level.hpp"

namespace hmpc::detail {

Planner::Planner(const RobotModel& model, const JointLimits& limits,
                 const ControllerSettings& settings, int N_max)
    : model_(model), limits_(limits), settings_(settings) {
  const int nv = model.nv();
  targets_.q = Matrix::Zero(nv, N_max);
  targets_.v = Matrix::Zero(nv, N_max);
  enabled_ = settings.planner_horizon > 0.0;
  if (!enabled_) return;
  step_ = settings.planner_dt;
  knots_ = static_cast<int>(std::lround(settings.planner_horizon / step_)) + 1;
  oracle_.max_iterations = settings.planner_iterations;
  guess_ = Matrix::Zero(nv, knots_);
  workspace_ = std::make_unique<PlanWorkspace>(model_, knots_);
  plan_.q = Matrix::Zero(nv, knots_);
  plan_.v = Matrix::Zero(nv, knots_);
  plan_.a = Matrix::Zero(nv, knots_);
  start_.q0 = Vector::Zero(nv);
  start_.v0 = Vector::Zero(nv);
  start_.a_guess = &guess_;
  start_.secondary_weight = settings.planner_secondary_weight;
  // The limit margin's band: a depth of limit_margin_tolerance costs
  // planner_margin_weight.
  if (settings.limit_margin_fraction > 0.0) {
    limit_margin_band(limits_, settings.limit_margin_fraction, start_.band_lo, start_.band_hi);
    start_.band_weight = settings.planner_margin_weight /
                         (settings.limit_margin_tolerance * settings.limit_margin_tolerance);
  }
}

void Planner::reset() noexcept {
  have_plan_ = false;
  targets_.valid = false;
}

void Planner::update(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                     const TaskReference& reference) noexcept {
  if (!enabled_) return;
  const double dt = settings_.dt;
  const bool due =
      !have_plan_ || t < t_plan_ - 0.5 * dt || t - t_plan_ >= settings_.planner_period - 0.5 * dt;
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
}

void Planner::replan(double t, const TaskReference& reference) {
  const int K = knots_ - 1;
  // The last plan's accelerations at the new knots (piecewise constant; an
  // exact shift when planner_period is a multiple of planner_dt).
  guess_.setZero();
  if (have_plan_)
    for (int i = 0; i < K; ++i) {
      const double s = t + i * step_ - t_plan_;
      const int j = static_cast<int>(std::floor(s / step_ + 1e-9));
      if (j >= 0 && j < K) guess_.col(i) = plan_.a.col(j);
    }
  start_.t0 = t;
  plan_from(model_, reference, limits_, step_, oracle_, start_, *workspace_, plan_);
  t_plan_ = t;
  have_plan_ = plan_.q.allFinite() && plan_.v.allFinite() && plan_.a.allFinite();
}

void Planner::sample(double t) {
  if (!have_plan_) {
    targets_.valid = false;
    return;
  }
  const int K = knots_ - 1;
  const double dt = settings_.dt;
  for (Eigen::Index k = 1; k <= targets_.q.cols(); ++k) {
    const double s = std::max(0.0, t + static_cast<double>(k) * dt - t_plan_);
    const int i = static_cast<int>(std::floor(s / step_ + 1e-9));
    if (i >= K) {
      targets_.q.col(k - 1) = plan_.q.col(K);
      targets_.v.col(k - 1) = plan_.v.col(K);
      continue;
    }
    const double r = s - i * step_;
    targets_.q.col(k - 1) = plan_.q.col(i) + r * plan_.v.col(i) + (0.5 * r * r) * plan_.a.col(i);
    targets_.v.col(k - 1) = plan_.v.col(i) + r * plan_.a.col(i);
  }
  targets_.valid = true;
}

}  // namespace hmpc::detail
