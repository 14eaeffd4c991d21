// The trajectory optimiser (trajectory_optimizer.hpp): sequential convex
// programming over a plan of K periods; each convex subproblem is a box-constrained linear-
// quadratic problem over the K periods, solved by a primal-dual interior-
// point method whose Newton steps are Riccati recursions (O(K nv^3) each).
//
// Stage k = 0..K-1: state x_k = [q_k; v_k] (2 nv), input u_k = a_k (nv),
//   x_{k+1} = A x_k + B u_k,  A = [I dt I; 0 I],  B = [dt^2/2 I; dt I],
// x_0 the start. Boxes: q_k within the position limits and the trust
// region, v_k within the velocity limits, a_k within the acceleration
// limits. The cost of x_k (k = 1..K) is the Gauss-Newton model of the pose
// residuals at q_k; the cost of u_k is rho |a_k / a_max|^2. Every iterate of
// the interior-point method meets the dynamics exactly; the accepted plan
// is re-integrated from its (clipped) accelerations as the kinematic plant
// integrates them, so the plan the closed loop replays (or the planner
// pulls toward) is the one whose cost was measured.
#include "hmpc/planning/trajectory_optimizer.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "box_lq.hpp"
#include "hmpc/planning/viability.hpp"
#include "hmpc/robot/kinematics.hpp"

namespace hmpc {

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::Converged:
      return "converged";
    case PlanStatus::TrustRegion:
      return "trust_region";
    case PlanStatus::MaxIterations:
      return "max_iterations";
    case PlanStatus::QpFailed:
      return "qp_failed";
    case PlanStatus::Interrupted:
      return "interrupted";
  }
  return "?";
}

void PlanSettings::validate() const {
  const auto need = [](bool ok, const char* field, const char* what, double x) {
    if (!ok)
      throw std::invalid_argument(std::string("PlanSettings.") + field + ": must be " + what +
                                  ", got " + number_text(x));
  };
  need(max_iterations >= 1 && max_iterations <= 100000, "max_iterations", "in [1, 100000]",
       max_iterations);
  need(std::isfinite(trust_region) && trust_region > 0, "trust_region", "finite and > 0 rad",
       trust_region);
  need(std::isfinite(min_trust_region) && min_trust_region > 0 && min_trust_region <= trust_region,
       "min_trust_region", "finite, > 0 and <= trust_region", min_trust_region);
  need(std::isfinite(relative_tolerance) && relative_tolerance >= 0, "relative_tolerance",
       "finite and >= 0", relative_tolerance);
  need(std::isfinite(absolute_tolerance) && absolute_tolerance >= 0, "absolute_tolerance",
       "finite and >= 0", absolute_tolerance);
  need(std::isfinite(acceleration_weight) && acceleration_weight > 0, "acceleration_weight",
       "finite and > 0", acceleration_weight);
  need(std::isfinite(position_scale) && position_scale > 0, "position_scale", "finite and > 0 m",
       position_scale);
  need(std::isfinite(orientation_scale) && orientation_scale > 0, "orientation_scale",
       "finite and > 0 rad", orientation_scale);
  need(std::isfinite(qp_tolerance) && qp_tolerance > 0, "qp_tolerance", "finite and > 0",
       qp_tolerance);
}

namespace {

/// The limits are kept with this much room in the subproblems (rad, rad/s,
/// rad/s^2): the interior-point answer is re-integrated from its clipped
/// accelerations, and rounding must not carry the plan past a limit.
constexpr double kLimitRoom = 1e-9;

/// The pose residuals of the high-priority directions along a trajectory.
/// Sized at construction for K + 1 steps of an nv-joint model; reset() and
/// evaluate() do not allocate.
class Residuals {
 public:
  /// Step k = 0..K's residual holds at most 6 + nv rows (the task's
  /// directions and one per joint outside the band).
  Residuals(const RobotModel& model, int K)
      : model_(model), K_(K), kin_(model), refs_(K + 1), masks_(K + 1), lows_(K + 1) {
    const int nv = model.nv();
    r_.assign(K + 1, Vector::Zero(6 + nv));
    G_.assign(K + 1, Vector::Zero((6 + nv) * nv));
    rows_.assign(K + 1, 0);
    scratch_ = Vector::Zero(6 + nv);
  }

  /// Steps k = 0..K at start.t0 + k dt; the secondary directions (those of
  /// a phase's low mask that are not high) weigh start.secondary_weight
  /// relative to the high ones (0: left out). With a band
  /// (start.band_lo/hi, nv): a joint q_k,j outside [band_lo_j, band_hi_j]
  /// adds the residual sqrt(band_weight) times its distance to the band
  /// (rad), per step. `s` and `start` must outlive the evaluations.
  void reset(const TaskReference& reference, double dt, const PlanSettings& s,
             const PlanStart& start) {
    s_ = &s;
    sw_ = std::sqrt(start.secondary_weight);
    const bool band = start.band_lo.size() == model_.nv() && start.band_hi.size() == model_.nv();
    bw_ = band ? std::sqrt(start.band_weight) : 0.0;
    band_lo_ = &start.band_lo;
    band_hi_ = &start.band_hi;
    for (int k = 0; k <= K_; ++k) {
      reference.sample(start.t0 + k * dt, refs_[k]);
      const Priorities& p =
          reference.spec().phases.at(static_cast<std::size_t>(refs_[k].phase)).priorities;
      masks_[k] = p.high;
      for (int i = 0; i < 6; ++i) lows_[k][i] = sw_ > 0 && p.low[i] && !p.high[i];
    }
  }

  /// sum_k |r_k|^2 over k = 1..K at q (nv x (K+1)). With jacobians, also
  /// the residuals r(k) and their Jacobians in q_k, G(k); without, r and G
  /// keep what they held.
  double evaluate(const Matrix& q, bool jacobians) {
    double F = 0;
    const int nv = model_.nv();
    for (int k = 1; k <= K_; ++k) {
      const DirectionMask& m = masks_[k];
      const DirectionMask& lo = lows_[k];
      if (jacobians)
        compute_pose_jacobian(model_, kin_, q.col(k));
      else
        compute_pose(model_, kin_, q.col(k));
      const Vector3 ep = kin_.p - refs_[k].p;
      const Matrix3 E = kin_.R * refs_[k].R.transpose();
      const Vector3 eo = log3(E);
      int rows = 0;
      for (int i = 0; i < 6; ++i) rows += (m[i] || lo[i]) ? 1 : 0;
      if (bw_ > 0)
        for (int j = 0; j < nv; ++j)
          rows += (q(j, k) < (*band_lo_)[j] || q(j, k) > (*band_hi_)[j]) ? 1 : 0;
      // Views of exactly rows x nv on buffers of capacity 6 + nv rows; Gk
      // is written only with jacobians.
      Eigen::Map<Vector> rk(jacobians ? r_[k].data() : scratch_.data(), rows);
      Eigen::Map<Matrix> Gk(G_[k].data(), rows, nv);
      // d log(E) for E -> exp(dtheta) E = E exp(E^T dtheta): jlog3(E) E^T dtheta,
      // dtheta = J_angular dq (world axes).
      const Matrix3 Lo = jacobians ? Matrix3(jlog3(E) * E.transpose()) : Matrix3::Identity();
      int row = 0;
      for (int i = 0; i < 3; ++i)
        if (m[i] || lo[i]) {
          const double f = (m[i] ? 1.0 : sw_) / s_->position_scale;
          rk[row] = f * ep[i];
          if (jacobians) Gk.row(row) = f * kin_.J.row(i);
          ++row;
        }
      for (int i = 0; i < 3; ++i)
        if (m[3 + i] || lo[3 + i]) {
          const double f = (m[3 + i] ? 1.0 : sw_) / s_->orientation_scale;
          rk[row] = f * eo[i];
          if (jacobians) Gk.row(row).noalias() = f * (Lo.row(i) * kin_.J.bottomRows(3));
          ++row;
        }
      if (bw_ > 0)
        for (int j = 0; j < nv; ++j) {
          const double d = q(j, k) - std::clamp(q(j, k), (*band_lo_)[j], (*band_hi_)[j]);
          if (d == 0.0) continue;
          rk[row] = bw_ * d;
          if (jacobians) {
            Gk.row(row).setZero();
            Gk(row, j) = bw_;
          }
          ++row;
        }
      assert(row == rows);
      F += rk.squaredNorm();
      if (jacobians) rows_[k] = rows;
    }
    return F;
  }

  /// Step k = 1..K's residual (rows) and its Jacobian in q_k (rows x nv)
  /// at the last evaluation with jacobians.
  Eigen::Map<const Vector> r(int k) const { return {r_[k].data(), rows_[k]}; }
  Eigen::Map<const Matrix> G(int k) const { return {G_[k].data(), rows_[k], model_.nv()}; }

 private:
  const RobotModel& model_;
  const PlanSettings* s_ = nullptr;
  int K_;
  KinematicsData kin_;
  double sw_ = 0.0;  ///< sqrt of the secondary directions' relative weight
  double bw_ = 0.0;  ///< sqrt of the band's weight, 1/rad (0: no band)
  const Vector *band_lo_ = nullptr, *band_hi_ = nullptr;  ///< the start's, nv (rad)
  std::vector<TaskSample> refs_;
  std::vector<DirectionMask> masks_, lows_;  ///< high; secondary (weighed sw_)
  std::vector<Vector> r_, G_;                ///< per step: capacity 6 + nv rows (G_: column-major)
  std::vector<int> rows_;
  Vector scratch_;  ///< r when !jacobians
};

/// q, v (nv x (K+1)) from a (nv x (K+1), the last column unused) and the
/// start (q0, v0) as the kinematic plant integrates them
/// (hmpc/sim/simulator.hpp).
void integrate(const Vector& q0, const Vector& v0, double dt, const Matrix& a, Matrix& q,
               Matrix& v) {
  const Eigen::Index K = a.cols() - 1;
  q.resize(a.rows(), K + 1);
  v.resize(a.rows(), K + 1);
  q.col(0) = q0;
  v.col(0) = v0;
  for (Eigen::Index k = 0; k < K; ++k) {
    q.col(k + 1) = q.col(k) + dt * v.col(k) + (0.5 * dt * dt) * a.col(k);
    v.col(k + 1) = v.col(k) + dt * a.col(k);
  }
}

/// a (nv x steps, rad/s^2) clipped, knot by knot along its rollout from
/// (q0, v0) with step dt, into the viable box (hmpc/planning/viability.hpp):
/// from a viable start the rollout then keeps the limits. The last column
/// (unused) is left as it is. q, v, lb, ub: scratch of size nv.
void clip_viable(const JointLimits& limits, double dt, const Vector& q0, const Vector& v0,
                 Matrix& a, Vector& q, Vector& v, Vector& lb, Vector& ub) {
  q = q0;
  v = v0;
  for (Eigen::Index i = 0; i + 1 < a.cols(); ++i) {
    viable_acceleration_bounds(limits, dt, q, v, lb, ub, 0.0);
    auto ai = a.col(i);
    ai = ai.cwiseMax(lb).cwiseMin(ub);
    q += dt * v + (0.5 * dt * dt) * ai;
    v += dt * ai;
  }
}

bool within_limits(const Matrix& q, const Matrix& v, const JointLimits& L) {
  for (Eigen::Index k = 0; k < q.cols(); ++k)
    for (Eigen::Index j = 0; j < q.rows(); ++j)
      if (!(q(j, k) >= L.q_min[j] && q(j, k) <= L.q_max[j] && std::abs(v(j, k)) <= L.v_max[j]))
        return false;
  return true;
}

}  // namespace

/// Everything plan_from writes into besides the plan, and the state of an
/// optimisation in progress (begin, advance).
struct PlanWorkspace::Impl {
  Impl(const RobotModel& robot, int steps)
      : model(robot),
        res(robot, steps - 1),
        lq(robot.nv(), steps - 1, 1.0),
        x(Matrix::Zero(2 * robot.nv(), steps)),
        u(Matrix::Zero(robot.nv(), steps - 1)),
        qn(Matrix::Zero(robot.nv(), steps)),
        vn(Matrix::Zero(robot.nv(), steps)),
        an(Matrix::Zero(robot.nv(), steps)),
        r(Vector::Zero(6 + robot.nv())),
        Gq(Vector::Zero(6 + robot.nv())),
        dq(Vector::Zero(robot.nv())),
        qc(Vector::Zero(robot.nv())),
        vc(Vector::Zero(robot.nv())),
        lb(Vector::Zero(robot.nv())),
        ub(Vector::Zero(robot.nv())) {}

  /// Where the optimisation is: the next unit of work advance() runs.
  enum class Phase {
    Idle,         ///< nothing begun, or the plan is final
    Build,        ///< the stopping tests, then the next subproblem's model and start
    Interior,     ///< one interior-point iteration of the subproblem
    Candidate,    ///< the subproblem's answer rolled out and its true cost
    Relinearise,  ///< the residuals' Jacobians along the accepted plan
  };

  void begin(const TaskReference& reference, const JointLimits& limits, double dt,
             const PlanSettings& settings, const PlanStart& start, TrajectoryPlan& plan);
  /// One unit of work (the phase's); the plan is final when phase is Idle.
  void unit(const std::atomic<int>* stop);
  /// After the subproblem's interior point: its answer (x, u) tried.
  void end_subproblem(bool converged);
  void finish(PlanStatus status);
  double a_cost(const Matrix& a) const {
    double c = 0;
    for (int k = 0; k < K; ++k) c += a.col(k).cwiseQuotient(limits->a_max).squaredNorm();
    return settings->acceleration_weight * c;
  }

  const RobotModel& model;
  Residuals res;
  BoxLq lq;
  Matrix x, u, qn, vn, an;
  Vector r, Gq, dq, qc, vc, lb, ub;  ///< r, Gq: 6 + nv; the others nv

  // The optimisation in progress (begin()): its inputs, which must outlive
  // it, and its state.
  const JointLimits* limits = nullptr;
  const PlanSettings* settings = nullptr;
  const PlanStart* start = nullptr;
  TrajectoryPlan* plan = nullptr;
  double dt = 0.0;
  int K = 0;
  Phase phase = Phase::Idle;
  double F = 0.0;      ///< the true cost of the plan
  double delta = 0.0;  ///< the trust region, rad
  double predicted = 0.0, ratio = 0.0, step = 0.0;
  int ip_iterations = 0;  ///< of the subproblem in progress
  long work = 0;          ///< units since begin()
  double seconds = 0.0;   ///< wall time inside begin() and advance()
};

namespace {

/// Interior-point iterations of one subproblem at most.
constexpr int kMaxInteriorIterations = 200;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void PlanWorkspace::Impl::begin(const TaskReference& reference, const JointLimits& lim,
                                double step_dt, const PlanSettings& s, const PlanStart& st,
                                TrajectoryPlan& p) {
  const auto t_begin = std::chrono::steady_clock::now();
  limits = &lim;
  settings = &s;
  start = &st;
  plan = &p;
  dt = step_dt;
  const int nv = model.nv();
  const int steps = static_cast<int>(x.cols());
  const Vector& q0 = st.q0;
  const Vector& v0 = st.v0;
  K = steps - 1;
  p.info = PlanInfo{};
  p.a.setZero(nv, steps);
  if (st.a_guess && st.a_guess->rows() == nv && st.a_guess->cols() == steps) {
    p.a = *st.a_guess;
    clip_viable(lim, dt, q0, v0, p.a, qc, vc, lb, ub);
  }
  p.a.col(K).setZero();
  integrate(q0, v0, dt, p.a, p.q, p.v);
  // A guess that leaves the limits is no start: the joints held at zero
  // acceleration instead (within the limits if the start can be kept).
  if (st.a_guess && !within_limits(p.q, p.v, lim)) {
    p.a.setZero();
    integrate(q0, v0, dt, p.a, p.q, p.v);
  }
  res.reset(reference, dt, s, st);
  F = res.evaluate(p.q, true) + a_cost(p.a);
  p.info.initial_cost = F;

  lq.set_dt(dt);
  lq.R = (2.0 * s.acceleration_weight) * lim.a_max.array().square().inverse().matrix();
  lq.uhi = (lim.a_max.array() - kLimitRoom).matrix();
  lq.ulo = -lq.uhi;
  for (int k = 1; k <= K; ++k) {
    lq.xhi[k].tail(nv) = (lim.v_max.array() - kLimitRoom).matrix();
    lq.xlo[k].tail(nv) = -lq.xhi[k].tail(nv);
  }
  delta = s.trust_region;
  p.info.status = PlanStatus::MaxIterations;
  phase = Phase::Build;
  work = 1;
  seconds = seconds_since(t_begin);
}

void PlanWorkspace::Impl::finish(PlanStatus status) {
  plan->info.status = status;
  plan->info.cost = F;
  phase = Phase::Idle;
}

void PlanWorkspace::Impl::unit(const std::atomic<int>* stop) {
  const int nv = model.nv();
  TrajectoryPlan& p = *plan;
  PlanInfo& info = p.info;
  const PlanSettings& s = *settings;
  const JointLimits& L = *limits;
  ++work;
  switch (phase) {
    case Phase::Idle:
      return;
    case Phase::Build: {
      if (info.iterations >= s.max_iterations) return finish(PlanStatus::MaxIterations);
      if (stop && stop->load() != 0) return finish(PlanStatus::Interrupted);
      if (F <= s.absolute_tolerance * K) return finish(PlanStatus::Converged);
      // The Gauss-Newton model: |r_k + G_k (q_k - qbar_k)|^2 = q_k^T G^T G q_k
      // + 2 (r_k - G_k qbar_k)^T G_k q_k + const; 1/2 x^T Q x + c^T x with Q = 2 G^T G.
      for (int k = 1; k <= K; ++k) {
        const auto G = res.G(k);
        const Eigen::Index rows = G.rows();
        auto Gqk = Gq.head(rows), rk = r.head(rows);
        lq.Qq[k].noalias() = 2.0 * G.transpose() * G;
        Gqk.noalias() = G * p.q.col(k);
        rk = res.r(k) - Gqk;
        lq.c[k].setZero();
        lq.c[k].head(nv).noalias() = 2.0 * G.transpose() * rk;
        for (int j = 0; j < nv; ++j) {
          const double lo = L.q_min[j] + kLimitRoom, hi = L.q_max[j] - kLimitRoom;
          lq.xlo[k][j] = std::min(std::max(lo, p.q(j, k) - delta), hi - kLimitRoom);
          lq.xhi[k][j] = std::max(std::min(hi, p.q(j, k) + delta), lq.xlo[k][j] + kLimitRoom);
        }
      }
      x.topRows(nv) = p.q;
      x.bottomRows(nv) = p.v;
      u = p.a.leftCols(K);
      ip_iterations = 0;
      if (lq.start(x, u, s.qp_tolerance))
        phase = Phase::Interior;
      else
        end_subproblem(false);
      return;
    }
    case Phase::Interior: {
      const int st = lq.step();
      ++ip_iterations;
      if (st > 0) {
        lq.finish(x, u);
        end_subproblem(true);
      } else if (st < 0) {
        end_subproblem(false);  // x, u: the subproblem's start
      } else if (ip_iterations >= kMaxInteriorIterations) {
        lq.finish(x, u);
        end_subproblem(false);
      }
      return;
    }
    case Phase::Candidate: {
      integrate(start->q0, start->v0, dt, an, qn, vn);
      const double Fn = within_limits(qn, vn, L) ? res.evaluate(qn, false) + a_cost(an)
                                                 : std::numeric_limits<double>::infinity();
      const double gain = F - Fn;
      if (gain > 0) {
        ratio = gain / predicted;
        step = (qn - p.q).cwiseAbs().maxCoeff();
        p.q = qn;
        p.v = vn;
        p.a = an;
        ++info.accepted;
        const bool small = gain <= s.relative_tolerance * F;
        F = Fn;
        if (small) return finish(PlanStatus::Converged);
        if (ratio > 0.75 && step > 0.5 * delta) delta = std::min(4.0 * delta, 10.0);
        if (ratio < 0.25) delta *= 0.5;
        phase = Phase::Relinearise;
      } else {
        delta *= 0.25;
        phase = Phase::Build;
      }
      if (delta < s.min_trust_region) return finish(PlanStatus::TrustRegion);
      return;
    }
    case Phase::Relinearise:
      res.evaluate(p.q, true);
      phase = Phase::Build;
      return;
  }
}

void PlanWorkspace::Impl::end_subproblem(bool converged) {
  const int nv = model.nv();
  TrajectoryPlan& p = *plan;
  PlanInfo& info = p.info;
  const PlanSettings& s = *settings;
  const JointLimits& L = *limits;
  // An answer short of the tolerance is still tried: it meets the dynamics,
  // and the true cost decides whether it is kept.
  ++info.iterations;
  if (!converged) ++info.qp_inexact;
  if (!u.allFinite() || !x.allFinite()) {
    ++info.qp_failures;
    if (info.accepted == 0 && info.qp_failures >= 3) return finish(PlanStatus::QpFailed);
    delta *= 0.25;
    if (delta < s.min_trust_region) return finish(PlanStatus::TrustRegion);
    phase = Phase::Build;
    return;
  }
  an.setZero();
  an.leftCols(K) = u.cwiseMax(-L.a_max.replicate(1, K)).cwiseMin(L.a_max.replicate(1, K));
  // The model's cost at the answer, for the predicted gain.
  double model_F = a_cost(an);
  for (int k = 1; k <= K; ++k) {
    const auto G = res.G(k);
    auto Gqk = Gq.head(G.rows()), rk = r.head(G.rows());
    dq = x.col(k).head(nv) - p.q.col(k);
    Gqk.noalias() = G * dq;
    rk = res.r(k) + Gqk;
    model_F += rk.squaredNorm();
  }
  predicted = F - model_F;
  // The model promises nothing more here.
  if (predicted <= s.relative_tolerance * F) return finish(PlanStatus::Converged);
  phase = Phase::Candidate;
}

PlanWorkspace::PlanWorkspace(const RobotModel& model, int steps)
    : nv_(model.nv()), steps_(steps), impl_(std::make_unique<Impl>(model, steps)) {}
PlanWorkspace::~PlanWorkspace() = default;

void PlanWorkspace::begin(const TaskReference& reference, const JointLimits& limits, double dt,
                          const PlanSettings& settings, const PlanStart& start,
                          TrajectoryPlan& plan) {
  impl_->begin(reference, limits, dt, settings, start, plan);
}

bool PlanWorkspace::advance(long budget, const std::atomic<int>* stop) {
  Impl& w = *impl_;
  if (w.phase == Impl::Phase::Idle) return true;
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < budget && w.phase != Impl::Phase::Idle; ++i) w.unit(stop);
  w.seconds += seconds_since(t0);
  w.plan->info.plan_seconds = w.seconds;
  return w.phase == Impl::Phase::Idle;
}

void PlanWorkspace::interrupt() {
  Impl& w = *impl_;
  if (w.phase == Impl::Phase::Idle) return;
  w.finish(PlanStatus::Interrupted);
  w.plan->info.plan_seconds = w.seconds;
}

bool PlanWorkspace::active() const { return impl_->phase != Impl::Phase::Idle; }

long PlanWorkspace::work() const { return impl_->work; }

void check_plan(const RobotModel& model, const JointLimits& limits, double dt, int steps,
                const PlanSettings& settings) {
  settings.validate();
  const int nv = model.nv();
  if (steps < 2)
    throw std::invalid_argument("plan: steps must be >= 2, got " + std::to_string(steps));
  if (!(std::isfinite(dt) && dt > 0))
    throw std::invalid_argument("plan: dt must be finite and > 0");
  for (const Vector* x : {&limits.q_min, &limits.q_max, &limits.v_max, &limits.a_max})
    if (x->size() != nv || !x->allFinite())
      throw std::invalid_argument("plan: limits must be finite, of size nv = " +
                                  std::to_string(nv));
  if ((limits.q_max - limits.q_min).minCoeff() <= 4 * kLimitRoom ||
      limits.v_max.minCoeff() <= 2 * kLimitRoom || limits.a_max.minCoeff() <= 2 * kLimitRoom)
    throw std::invalid_argument("plan: every limit range must be positive");
  // Doubles per step: the subproblem's Q (nv^2), the Riccati factorisation's
  // P (4 nv^2), gain and cross term (2 nv^2 each) and input Hessian's factor
  // (nv^2), the residuals' Jacobians and residuals (nv^2 + 7 nv + 6); the
  // interior point's 28 flat vectors (84 nv), the subproblem's other
  // per-step vectors (9 nv), the iterates and the plan (9 nv); 64 for the
  // sampled reference and the rest.
  const double bytes = 8.0 * steps * (11.0 * nv * nv + 109.0 * nv + 64.0);
  if (bytes > kMaxPlanBytes)
    throw std::invalid_argument(
        "plan: planning " + std::to_string(steps) + " steps of a " + std::to_string(nv) +
        "-joint arm needs about " + std::to_string(static_cast<long long>(bytes / (1 << 20))) +
        " MiB, more than the " + std::to_string(static_cast<long long>(kMaxPlanBytes / (1 << 20))) +
        " MiB allowed: shorten the task");
  const Vector& q0 = model.home();
  if ((q0.array() < limits.q_min.array()).any() || (q0.array() > limits.q_max.array()).any())
    throw std::invalid_argument("plan: the home pose lies outside the position limits");
}

TrajectoryPlan plan_from(const RobotModel& model, const TaskReference& reference,
                         const JointLimits& limits, double dt, int steps,
                         const PlanSettings& settings, const PlanStart& start,
                         const std::atomic<int>* stop) {
  PlanWorkspace ws(model, steps);
  TrajectoryPlan plan;
  plan_from(model, reference, limits, dt, settings, start, ws, plan, stop);
  return plan;
}

void plan_from(const RobotModel& model, const TaskReference& reference, const JointLimits& limits,
               double dt, const PlanSettings& settings, const PlanStart& start,
               PlanWorkspace& workspace, TrajectoryPlan& plan, const std::atomic<int>* stop) {
  assert(workspace.nv() == model.nv());
  (void)model;
  workspace.begin(reference, limits, dt, settings, start, plan);
  workspace.advance(std::numeric_limits<long>::max(), stop);
}

}  // namespace hmpc
