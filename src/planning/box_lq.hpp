#pragma once
// The trajectory optimiser's convex subproblem (private header, included by
// trajectory_optimizer.cpp and its unit test): a box-constrained linear-
// quadratic problem over K periods of the joint double integrator, solved
// by a primal-dual interior-point method whose Newton steps are Riccati
// recursions, O(K nv^3) each.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <vector>

#include "hmpc/common.hpp"

namespace hmpc {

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

  /// The Newton direction d (flat layout, K (3 nv)) of min 1/2 d^T (H +
  /// diag(D)) d + rhs^T d on the dynamics' tangent space (d x_0 = 0), H the
  /// cost Hessian of Qq and R: factor() then newton(), as every interior-
  /// point iteration takes it, exposed for the tests; false when an input
  /// Hessian has no Cholesky factor. Does not allocate when d has its size.
  bool newton_direction(const Vector& D, const Vector& rhs, Vector& d) {
    if (!factor(D)) return false;
    newton(rhs, d);
    return true;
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

}  // namespace hmpc
