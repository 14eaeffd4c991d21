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

#include <Eigen/Cholesky>
#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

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

/// min sum_{k=1..K} 1/2 x_k^T Q_k x_k + c_k^T x_k + sum_{k=0..K-1} 1/2 u_k^T R_k u_k
/// s.t. x_{k+1} = A x_k + B u_k (x_0 given), xlo_k <= x_k <= xhi_k,
/// ulo <= u_k <= uhi; Q_k = blkdiag(Qq_k, 0) (nv x nv on the positions),
/// R_k diagonal > 0. Primal-dual interior point (Mehrotra's predictor-
/// corrector) from a start that meets the dynamics; the boxes may be
/// violated at the start (slacks carry the residual).
class BoxLq {
 public:
  BoxLq(int nv, int K, double dt) : nv_(nv), nx_(2 * nv), K_(K), dt_(dt) {
    Qq.assign(K + 1, Matrix::Zero(nv, nv));
    c.assign(K + 1, Vector::Zero(nx_));
    R = Vector::Ones(nv);
    xlo.assign(K + 1, Vector::Zero(nx_));
    xhi.assign(K + 1, Vector::Zero(nx_));
    ulo = Vector::Zero(nv);
    uhi = Vector::Zero(nv);
    P_.assign(K + 1, Matrix::Zero(nx_, nx_));
    p_.assign(K + 1, Vector::Zero(nx_));
    Kf_.assign(K, Matrix::Zero(nv, nx_));
    kf_.assign(K, Vector::Zero(nv));
    Hu_.assign(K, Eigen::LLT<Matrix>(nv));
    Hxu_.assign(K, Matrix::Zero(nx_, nv));
    const int n = K * (nx_ + nv_);
    for (Vector* b : {&w_,       &lo_,      &hi_,      &width_,   &sl_,     &su_,     &g_,
                      &h_,       &ll_,      &lu_,      &dw_,      &dsl_,    &dsu_,    &dll_,
                      &dlu_,     &rl_,      &ru_,      &D_,       &corr_l_, &corr_u_, &dw_aff_,
                      &dsl_aff_, &dsu_aff_, &dll_aff_, &dlu_aff_, &tl_,     &tu_,     &rhs_})
      *b = Vector::Zero(n);
    PB_ = Matrix::Zero(nx_, nv);
    Hu_tmp_ = Matrix::Zero(nv, nv);
    Pk_ = Matrix::Zero(nx_, nx_);
    gu_ = Vector::Zero(nv);
    bt_ = Vector::Zero(nv);
    pk_ = Vector::Zero(nx_);
    dx_ = Vector::Zero(nx_);
    lam_ = Vector::Zero(nx_);
    next_ = Vector::Zero(nx_);
  }

  /// The period dt (s) of the dynamics; the sizes stay those of the
  /// construction.
  void set_dt(double dt) { dt_ = dt; }

  // The problem (index k of Qq, c, xlo, xhi: the state x_k, k = 1..K).
  std::vector<Matrix> Qq;
  std::vector<Vector> c;
  Vector R;
  std::vector<Vector> xlo, xhi;
  Vector ulo, uhi;

  /// Solve from (x, u) (x: nx x (K+1), column 0 fixed; u: nv x K, meeting
  /// the dynamics). Returns false when it did not converge within
  /// max_iterations (x, u then hold the last iterate, which meets the
  /// dynamics and the boxes strictly) or failed (an empty box, a Newton
  /// matrix without a factor: x, u are left as they were). Does not
  /// allocate. start(), then step() until it returns nonzero, then
  /// finish(): the same solve one interior-point iteration at a time.
  bool solve(Matrix& x, Matrix& u, double tol, int max_iterations) {
    if (!start(x, u, tol)) return false;
    for (int it = 0; it < max_iterations; ++it) {
      const int r = step();
      if (r < 0) return false;
      if (r > 0) {
        finish(x, u);
        return true;
      }
    }
    finish(x, u);
    return false;
  }

  /// The interior-point start from (x, u), stopping tolerance tol; false
  /// when a box is empty (nothing to iterate).
  bool start(const Matrix& x, const Matrix& u, double tol) {
    // Every component is boxed (two sides); variables, slacks and duals in
    // one flat layout: per stage k = 0..K-1 [u_k (nv); x_{k+1} (nx)].
    Vector &w = w_, &lo = lo_, &hi = hi_, &width = width_, &sl = sl_, &su = su_, &g = g_;
    pack(x, u, w);
    for (int k = 0; k < K_; ++k) {
      const int o = k * (nx_ + nv_);
      lo.segment(o, nv_) = ulo;
      hi.segment(o, nv_) = uhi;
      lo.segment(o + nv_, nx_) = xlo[k + 1];
      hi.segment(o + nv_, nx_) = xhi[k + 1];
    }
    if (((hi - lo).array() <= 0).any()) return false;
    // Start: slacks at least a small fraction of the box inside.
    width = hi - lo;
    sl = (w - lo).cwiseMax(1e-3 * width);
    su = (hi - w).cwiseMax(1e-3 * width);
    gradient(w, g);
    gscale_ = std::max(1.0, g.lpNorm<Eigen::Infinity>());
    tol_ = tol;
    const double mu0 = 1e-2 * gscale_ * width.minCoeff();
    ll_ = mu0 * sl.cwiseInverse();
    lu_ = mu0 * su.cwiseInverse();
    return true;
  }

  /// One interior-point iteration after start(): 1 when the iterate has
  /// converged (nothing moved), 0 after a step, -1 when the Newton matrix
  /// has no factor.
  int step() {
    const int n = K_ * (nx_ + nv_);
    Vector &w = w_, &lo = lo_, &hi = hi_, &sl = sl_, &su = su_, &g = g_;
    Vector &ll = ll_, &lu = lu_, &dw = dw_, &dsl = dsl_, &dsu = dsu_, &dll = dll_, &dlu = dlu_;
    Vector &rl = rl_, &ru = ru_, &D = D_, &corr_l = corr_l_, &corr_u = corr_u_;
    Vector &dw_aff = dw_aff_, &dsl_aff = dsl_aff_, &dsu_aff = dsu_aff_, &dll_aff = dll_aff_,
           &dlu_aff = dlu_aff_;
    const double tol = tol_, gscale = gscale_;
    gradient(w, g);
    rl = w - lo - sl;  // primal residuals of the boxes
    ru = hi - w - su;
    const double mu = (sl.dot(ll) + su.dot(lu)) / (2.0 * n);
    const double primal = std::max(rl.lpNorm<Eigen::Infinity>(), ru.lpNorm<Eigen::Infinity>());
    h_ = g - ll + lu;
    const double dual = reduced_gradient_norm(h_);
    if (mu <= tol * gscale && primal <= tol && dual <= tol * gscale) return 1;
    D = ll.cwiseQuotient(sl) + lu.cwiseQuotient(su);
    if (!factor(D)) return -1;
    // Predictor (sigma = 0).
    direction(g, rl, ru, sl, su, ll, lu, 0.0, nullptr, nullptr, dw_aff, dsl_aff, dsu_aff, dll_aff,
              dlu_aff);
    const double a_aff =
        std::min(max_step(sl, dsl_aff, ll, dll_aff), max_step(su, dsu_aff, lu, dlu_aff));
    const double mu_aff = ((sl + a_aff * dsl_aff).dot(ll + a_aff * dll_aff) +
                           (su + a_aff * dsu_aff).dot(lu + a_aff * dlu_aff)) /
                          (2.0 * n);
    const double sigma = std::pow(std::clamp(mu_aff / mu, 0.0, 1.0), 3);
    // Corrector: sigma mu and the second-order term of the predictor.
    corr_l = dsl_aff.cwiseProduct(dll_aff);
    corr_u = dsu_aff.cwiseProduct(dlu_aff);
    direction(g, rl, ru, sl, su, ll, lu, sigma * mu, &corr_l, &corr_u, dw, dsl, dsu, dll, dlu);
    const double step = 0.995 * std::min(max_step(sl, dsl, ll, dll), max_step(su, dsu, lu, dlu));
    const double alpha = std::min(1.0, step);
    w += alpha * dw;
    sl += alpha * dsl;
    su += alpha * dsu;
    ll += alpha * dll;
    lu += alpha * dlu;
    return 0;
  }

  /// The current iterate into (x, u).
  void finish(Matrix& x, Matrix& u) const { unpack(w_, x, u); }

 private:
  void pack(const Matrix& x, const Matrix& u, Vector& w) const {
    for (int k = 0; k < K_; ++k) {
      const int o = k * (nx_ + nv_);
      w.segment(o, nv_) = u.col(k);
      w.segment(o + nv_, nx_) = x.col(k + 1);
    }
  }
  void unpack(const Vector& w, Matrix& x, Matrix& u) const {
    for (int k = 0; k < K_; ++k) {
      const int o = k * (nx_ + nv_);
      u.col(k) = w.segment(o, nv_);
      x.col(k + 1) = w.segment(o + nv_, nx_);
    }
  }
  /// Gradient of the cost at w (flat layout).
  void gradient(const Vector& w, Vector& g) const {
    for (int k = 0; k < K_; ++k) {
      const int o = k * (nx_ + nv_);
      g.segment(o, nv_) = R.cwiseProduct(w.segment(o, nv_));
      g.segment(o + nv_, nx_) = c[k + 1];
      g.segment(o + nv_, nv_).noalias() += Qq[k + 1] * w.segment(o + nv_, nv_);
    }
  }
  /// A^T p and B^T p for a costate p (size nx): sums of its halves.
  void add_At(const Vector& p, Eigen::Ref<Vector> out) const {
    out.head(nv_) += p.head(nv_);
    out.tail(nv_) += dt_ * p.head(nv_) + p.tail(nv_);
  }
  const Vector& Bt(const Vector& p) {
    bt_ = (0.5 * dt_ * dt_) * p.head(nv_) + dt_ * p.tail(nv_);
    return bt_;
  }
  /// |reduced gradient|_inf of the Lagrangian gradient h (flat layout) on
  /// the dynamics' tangent space: the adjoint recursion.
  double reduced_gradient_norm(const Vector& h) {
    Vector &lam = lam_, &next = next_;
    lam.setZero();
    double r = 0;
    for (int k = K_ - 1; k >= 0; --k) {
      const int o = k * (nx_ + nv_);
      // The costate of x_{k+1}: d/dx_{k+1} of everything after.
      next = h.segment(o + nv_, nx_);
      if (k + 1 < K_) add_At(lam, next);
      lam = next;
      r = std::max(r, (h.segment(o, nv_) + Bt(lam)).lpNorm<Eigen::Infinity>());
    }
    return r;
  }
  /// The Riccati factorisation of the Newton matrix (cost Hessian + D).
  bool factor(const Vector& D) {
    // A = [I dt I; 0 I], B = [h I; dt I] (h = dt^2 / 2): every product with
    // them is a sum of nv x nv blocks of P, O(nv^2); only the input
    // Hessian's factorisation and the gain update are O(nv^3).
    const int n = nv_;
    const double h = 0.5 * dt_ * dt_, dt = dt_;
    P_[K_].setZero();
    P_[K_].topLeftCorner(n, n) = Qq[K_];
    P_[K_].diagonal() += D.segment((K_ - 1) * (nx_ + nv_) + nv_, nx_);
    Matrix &PB = PB_, &Hu = Hu_tmp_, &Pk = Pk_;
    for (int k = K_ - 1; k >= 0; --k) {
      const int o = k * (nx_ + nv_);
      const Matrix& P = P_[k + 1];
      PB.topRows(n) = h * P.topLeftCorner(n, n) + dt * P.topRightCorner(n, n);
      PB.bottomRows(n) = h * P.bottomLeftCorner(n, n) + dt * P.bottomRightCorner(n, n);
      Hu = h * PB.topRows(n) + dt * PB.bottomRows(n);  // B^T P B
      Hu.diagonal() += R + D.segment(o, nv_);
      Hu_[k].compute(Hu);
      if (Hu_[k].info() != Eigen::Success) return false;
      if (k == 0) break;
      Matrix& Hxu = Hxu_[k];  // A^T P B
      Hxu.topRows(n) = PB.topRows(n);
      Hxu.bottomRows(n) = dt * PB.topRows(n) + PB.bottomRows(n);
      Kf_[k] = Hxu.transpose();
      Hu_[k].solveInPlace(Kf_[k]);
      Kf_[k] *= -1.0;
      // A^T P A
      const auto P11 = P.topLeftCorner(n, n), P12 = P.topRightCorner(n, n),
                 P21 = P.bottomLeftCorner(n, n), P22 = P.bottomRightCorner(n, n);
      Pk.topLeftCorner(n, n) = P11;
      Pk.topRightCorner(n, n) = dt * P11 + P12;
      Pk.bottomLeftCorner(n, n) = dt * P11 + P21;
      Pk.bottomRightCorner(n, n) = (dt * dt) * P11 + dt * (P12 + P21) + P22;
      Pk.noalias() += Hxu * Kf_[k];
      Pk.topLeftCorner(n, n) += Qq[k];
      Pk.diagonal() += D.segment((k - 1) * (nx_ + nv_) + nv_, nx_);
      P_[k] = 0.5 * (Pk + Pk.transpose());
    }
    return true;
  }
  /// Newton direction for the linear term rhs (flat layout): min 1/2 d^T
  /// (H + D) d + rhs^T d on the dynamics' tangent space (d x_0 = 0).
  void newton(const Vector& rhs, Vector& d) {
    const int n = nv_;
    const double h = 0.5 * dt_ * dt_, dt = dt_;
    p_[K_] = rhs.segment((K_ - 1) * (nx_ + nv_) + nv_, nx_);
    Vector &gu = gu_, &pk = pk_;
    for (int k = K_ - 1; k >= 0; --k) {
      const int o = k * (nx_ + nv_);
      const Vector& p = p_[k + 1];
      gu = rhs.segment(o, n) + Bt(p);
      kf_[k] = gu;
      Hu_[k].solveInPlace(kf_[k]);
      kf_[k] *= -1.0;
      if (k == 0) break;
      pk = rhs.segment((k - 1) * (nx_ + nv_) + nv_, nx_);
      add_At(p, pk);
      pk.noalias() += Hxu_[k] * kf_[k];
      p_[k] = pk;
    }
    Vector& dx = dx_;
    dx.setZero();
    for (int k = 0; k < K_; ++k) {
      const int o = k * (nx_ + nv_);
      auto du = d.segment(o, n);  // written in place (d is sized by the caller)
      du = kf_[k];
      if (k > 0) du.noalias() += Kf_[k] * dx;
      dx.head(n) += dt * dx.tail(n) + h * du;  // A dx + B du
      dx.tail(n) += dt * du;
      d.segment(o + nv_, nx_) = dx;
    }
  }
  /// The search direction (slacks s = w - lo, hi - w; duals l >= 0):
  /// complementarity target target_mu, optional second-order corrections.
  void direction(const Vector& g, const Vector& rl, const Vector& ru, const Vector& sl,
                 const Vector& su, const Vector& ll, const Vector& lu, double target_mu,
                 const Vector* cl, const Vector* cu, Vector& dw, Vector& dsl, Vector& dsu,
                 Vector& dll, Vector& dlu) {
    // Complementarity rows: s l + s dl + l ds = target - corr.
    Vector &tl = tl_, &tu = tu_;
    tl = Vector::Constant(sl.size(), target_mu) - sl.cwiseProduct(ll);
    tu = Vector::Constant(su.size(), target_mu) - su.cwiseProduct(lu);
    if (cl) tl -= *cl;
    if (cu) tu -= *cu;
    // ds_l = dw + rl, ds_u = -dw + ru; dl = (t - l ds) / s.
    // Stationarity: (H + D) dw = -(g - ll + lu) + tl / sl - (ll / sl) rl - tu / su + (lu / su) ru.
    Vector& rhs = rhs_;
    rhs = g - ll + lu - tl.cwiseQuotient(sl) + ll.cwiseQuotient(sl).cwiseProduct(rl) +
          tu.cwiseQuotient(su) - lu.cwiseQuotient(su).cwiseProduct(ru);
    newton(rhs, dw);
    // Into the callers' vectors as blocks: every one is already of size n.
    const Eigen::Index n = dw.size();
    dsl.head(n) = dw + rl;
    dsu.head(n) = -dw + ru;
    dll.head(n) = (tl - ll.cwiseProduct(dsl)).cwiseQuotient(sl);
    dlu.head(n) = (tu - lu.cwiseProduct(dsu)).cwiseQuotient(su);
  }
  static double max_step(const Vector& s, const Vector& ds, const Vector& l, const Vector& dl) {
    double a = 1.0 / 0.995;
    for (Eigen::Index i = 0; i < s.size(); ++i) {
      if (ds[i] < 0) a = std::min(a, -s[i] / ds[i]);
      if (dl[i] < 0) a = std::min(a, -l[i] / dl[i]);
    }
    return a;
  }

  int nv_, nx_, K_;
  double dt_;
  std::vector<Matrix> P_;
  std::vector<Vector> p_;
  std::vector<Matrix> Kf_;
  std::vector<Vector> kf_;
  std::vector<Eigen::LLT<Matrix>> Hu_;
  std::vector<Matrix> Hxu_;
  // solve()'s iterates and directions (size K (nx + nv)) and the
  // recursions' scratch, sized at construction.
  Vector w_, lo_, hi_, width_, sl_, su_, g_, h_, ll_, lu_, dw_, dsl_, dsu_, dll_, dlu_, rl_, ru_,
      D_, corr_l_, corr_u_, dw_aff_, dsl_aff_, dsu_aff_, dll_aff_, dlu_aff_, tl_, tu_, rhs_;
  Matrix PB_, Hu_tmp_, Pk_;
  Vector gu_, bt_, pk_, dx_, lam_, next_;
  double gscale_ = 1.0, tol_ = 0.0;  ///< the solve's gradient scale and tolerance (start())
};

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
  // The Riccati factorisation keeps P (2nv x 2nv), the gain and the cross
  // term (2nv x nv each) and the input Hessian (nv x nv) for every step.
  const double bytes = 8.0 * steps * (14.0 * nv * nv + 40.0 * nv);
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
