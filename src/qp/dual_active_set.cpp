// hmpc's own dense QP backend: a dual active-set method of the
// Goldfarb-Idnani family in the form of DAQP (Arnstrom, Bemporad, Axehill
// 2022), written for hmpc's small dense QPs (n = 40..70, m = 2n [+ 6N]) and
// warm-started from the previous optimal working set. Algorithm, tolerances
// and statuses: include/hmpc/qp/qp.hpp and docs/qp.md.
//
// Notation. H = L L' (Cholesky, R = L'), v = L^{-1} g, u = L' x + v, so that
// 1/2 x'Hx + g'x = 1/2 |u|^2 - 1/2 |v|^2 (least-distance problem). A one-sided
// constraint c'x >= b (a lower side: c = a, b = lo; an upper side: c = -a,
// b = -hi; a bound: a = e_i) becomes m'u >= d with m = L^{-1} c and
// d = b + m'v. With the working set W (rows M_W of full row rank) the
// equality-constrained optimum is u = M_W' lambda, M_W M_W' lambda = d_W.
// The Gram matrix M_W M_W' is kept as L_W D_W L_W' and updated on every
// working-set change (append: O(|W| n); removal: a rank-one update of the
// trailing block, O(|W|^2)).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "hmpc/math/dense_kernels.hpp"
#include "qp/qp_internal.hpp"

namespace hmpc {
namespace {

/// Primal feasibility tolerance on the original rows: |violation| <=
/// kPrimalTol * (1 + |bound|) (or QpSettings::tolerance when smaller). hmpc's
/// priority bands are 2e-8 wide, so this must be well below that.
constexpr double kPrimalTol = 1e-10;
/// A new constraint is linearly dependent on the working set when its Gram
/// pivot is below kDependentTol * |m|^2 (sin^2 of its angle to span M_W).
constexpr double kDependentTol = 1e-12;

class DualActiveSetSolver final : public QpSolver {
 public:
  void setup(int n, int m, const QpSettings& settings) override {
    settings.validate();
    if (n < 1 || m < 0)
      throw std::invalid_argument("DualActiveSetSolver::setup: need n >= 1 and m >= 0");
    n_ = n;
    m_ = m;
    settings_ = settings;
    primal_tol_ = std::min(kPrimalTol, settings.tolerance);
    Lh_ = Matrix::Zero(n, n);
    inv_diag_ = Vector::Zero(n);
    v_ = Vector::Zero(n);
    u_ = Vector::Zero(n);
    x_ = Vector::Zero(n);
    mj_ = Vector::Zero(n);
    b_ = Vector::Zero(n);
    z_ = Vector::Zero(n);
    work_ = Vector::Zero(n);
    kkt_work_ = Vector::Zero(n + m);
    ax_ = Vector::Zero(m);
    lo_ = Vector::Zero(n + m);
    hi_ = Vector::Zero(n + m);
    Mw_ = RowMatrix::Zero(n, n);
    Lw_ = Matrix::Zero(n, n);
    Dw_ = Vector::Zero(n);
    dW_ = Vector::Zero(n);
    lam_ = Vector::Zero(n);
    lam_star_ = Vector::Zero(n);
    pW_ = Vector::Zero(n);
    res_ = Vector::Zero(n);
    delta_ = Vector::Zero(n);
    idx_.assign(n, 0);
    side_.assign(n, 0);
    eq_.assign(n, 0);
    prev_idx_.assign(n, 0);
    prev_side_.assign(n, 0);
    prev_k_ = 0;
    in_w_.assign(n + m, 0);
    first_.assign(m, 0);
    last_.assign(m, -1);
    // The sparse rows' copy: m rows of at most n/4 entries, and one more
    // entry for a row found dense while copied.
    sp_start_.assign(m + 1, 0);
    const std::size_t capacity = static_cast<std::size_t>(m) * n / 4 + 1;
    sp_col_.assign(capacity, 0);
    sp_val_.assign(capacity, 0.0);
    sparse_rows_ = 0;
    k_ = 0;
    cached_rows_ = 0;
    ready_ = true;
    warm_ = false;
  }

  QpStatus solve(const QpProblem& p, QpResult& r) noexcept override {
    r.iterations = 0;
    if (!ready_) return fail(r, QpStatus::NotSetup);
    // Rows the caller promises unchanged since the last solve keep their
    // finiteness and nonzero ranges (QpProblem::unchanged_rows).
    const int keep = std::clamp(p.unchanged_rows, 0, cached_rows_);
    cached_rows_ = 0;  // until this solve's rows are loaded
    const QpStatus pre = check_qp_problem(p, r, n_, m_, keep);
    if (pre != QpStatus::Solved) return fail(r, pre);
    p_ = &p;

    // Cholesky and triangular solves by the own kernels (math/dense_kernels.hpp;
    // not Eigen's: at these sizes its packing and small GEMMs cost more than
    // the arithmetic). Only the lower triangle of H is read.
    Lh_.template triangularView<Eigen::Lower>() = p.H;
    if (!cholesky_lower(Lh_.data(), n_, inv_diag_.data())) return fail(r, QpStatus::NumericalError);
    for (int i = 0; i < n_; ++i)
      if (!(Lh_(i, i) > 0.0) || !std::isfinite(Lh_(i, i))) return fail(r, QpStatus::NumericalError);
    v_ = p.g;
    lower_solve(Lh_.data(), n_, n_, inv_diag_.data(), v_.data());

    if (!load_constraints(p, keep)) return fail(r, QpStatus::Infeasible);
    cached_rows_ = m_;

    k_ = 0;
    std::fill(in_w_.begin(), in_w_.end(), 0);
    if (settings_.hot_start && warm_) {
      // Re-enter the previous optimal working set with lambda = 0 (dual
      // feasible); the main loop then repairs dual feasibility by dual steps.
      for (int e = 0; e < prev_k_; ++e) {
        const int i = prev_idx_[e], s = prev_side_[e];
        if (!side_exists(i, s)) continue;
        make_row(i, s);
        if (append(i, s, 0.0) != Append::Added) continue;  // dependent now: skip it
      }
    }
    warm_ = false;

    ax_valid_ = false;
    const QpStatus status = iterate(r.iterations);
    if (status == QpStatus::Solved || status == QpStatus::MaxIterations) {
      r.x = x_;
      r.y.setZero();
      for (int e = 0; e < k_; ++e) r.y[idx_[e]] = side_[e] * lam_[e];
    }
    const QpStatus final_status =
        detail::finish_result(p, r, status, kkt_work_, /*check_kkt=*/true,
                              status == QpStatus::Solved && ax_valid_ ? &ax_ : nullptr);
    if (final_status == QpStatus::Solved) {
      for (int e = 0; e < k_; ++e) {
        prev_idx_[e] = idx_[e];
        prev_side_[e] = side_[e];
      }
      prev_k_ = k_;
      warm_ = true;
    }
    return final_status;
  }

  void reset() noexcept override {
    warm_ = false;
    cached_rows_ = 0;
  }
  QpBackend backend() const override { return QpBackend::DualActiveSet; }

 private:
  enum class Append { Added, Dependent };

  /// Bounds of every constraint (n bounds, then m rows) with |b| >=
  /// kQpInfinity made infinite; per row its nonzero column range (rows
  /// below `keep` keep theirs from the last solve). False when an all-zero
  /// row has bounds that exclude 0.
  bool load_constraints(const QpProblem& p, int keep) noexcept {
    constexpr double inf = std::numeric_limits<double>::infinity();
    auto lower = [&](double b) { return b <= -kQpInfinity ? -inf : b; };
    auto upper = [&](double b) { return b >= kQpInfinity ? inf : b; };
    for (int i = 0; i < n_; ++i) {
      lo_[i] = lower(p.lb[i]);
      hi_[i] = upper(p.ub[i]);
    }
    for (int i = 0; i < m_; ++i) {
      lo_[n_ + i] = lower(p.lbA[i]);
      hi_[n_ + i] = upper(p.ubA[i]);
      if (i >= keep) {
        const double* row = p.A.data() + static_cast<std::ptrdiff_t>(i) * n_;
        int f = 0, l = n_ - 1;
        // Priority rows of unbounded directions are all zero, the others
        // dense from column 0: four entries per branch.
        while (f + 3 < n_ &&
               !((row[f] != 0.0) | (row[f + 1] != 0.0) | (row[f + 2] != 0.0) | (row[f + 3] != 0.0)))
          f += 4;
        while (f < n_ && row[f] == 0.0) ++f;
        // hmpc's block lower-triangular rows end in long zero runs: four
        // entries per branch.
        while (l - 3 >= f &&
               !((row[l] != 0.0) | (row[l - 1] != 0.0) | (row[l - 2] != 0.0) | (row[l - 3] != 0.0)))
          l -= 4;
        while (l >= f && row[l] == 0.0) --l;
        first_[i] = f;
        last_[i] = l;
      }
      if (last_[i] < first_[i]) {
        const double tol = primal_tol_;
        if (lo_[n_ + i] > tol * (1.0 + std::abs(lo_[n_ + i])) ||
            hi_[n_ + i] < -tol * (1.0 + std::abs(hi_[n_ + i])))
          return false;
      }
    }
    load_sparse_rows(p, keep);
    return true;
  }

  /// The sparse copy (CSR) of A's leading run of sparse rows (each with at
  /// most n/4 nonzeros: hmpc's joint rows, N (N + 1) nv entries of 2 N^2
  /// nv^2, and zero rows), which every product with those rows reads; the
  /// rows from the first dense one on are read dense. Rows below `keep` keep
  /// their copy from the last solve, so the hint changes no arithmetic.
  void load_sparse_rows(const QpProblem& p, int keep) noexcept {
    if (sparse_rows_ < keep) return;  // the run ends at an unchanged dense row
    std::size_t e = static_cast<std::size_t>(sp_start_[keep]);
    int i = keep;
    for (; i < m_; ++i) {
      // Copied until it holds more than n/4 entries (at most one more than
      // a sparse row: the capacity has room), then taken back.
      const double* row = p.A.data() + static_cast<std::ptrdiff_t>(i) * n_;
      const std::size_t start = e;
      for (int j = first_[i]; j <= last_[i] && 4 * (e - start) <= std::size_t(n_); ++j)
        if (row[j] != 0.0) {
          sp_col_[e] = j;
          sp_val_[e] = row[j];
          ++e;
        }
      if (4 * (e - start) > std::size_t(n_)) {
        e = start;
        break;
      }
      sp_start_[i] = static_cast<int>(start);
    }
    sp_start_[i] = static_cast<int>(e);
    sparse_rows_ = i;
  }

  /// a_row' x over the sparse copy (row < sparse_rows_).
  double sparse_dot(int row, const Vector& x) const noexcept {
    double acc = 0.0;
    for (int e = sp_start_[row]; e < sp_start_[row + 1]; ++e) acc += sp_val_[e] * x[sp_col_[e]];
    return acc;
  }

  bool side_exists(int i, int s) const noexcept {
    if (i >= n_ && last_[i - n_] < first_[i - n_]) return false;  // zero row
    return s > 0 ? std::isfinite(lo_[i]) : std::isfinite(hi_[i]);
  }

  /// mj_ = L^{-1} c and dj_ = b + mj_' v for side s of constraint i. The
  /// leading zeros of c (before its first nonzero f) stay zero in L^{-1} c,
  /// so only the trailing (n - f) block of L is used.
  void make_row(int i, int s) noexcept {
    int f;
    mj_.setZero();
    if (i < n_) {
      f = i;
      mj_[i] = s;
    } else {
      const int row = i - n_;
      f = first_[row];
      if (row < sparse_rows_) {
        for (int e = sp_start_[row]; e < sp_start_[row + 1]; ++e) mj_[sp_col_[e]] = s * sp_val_[e];
      } else {
        const double* a = p_->A.data() + static_cast<std::ptrdiff_t>(row) * n_;
        for (int j = f; j <= last_[row]; ++j) mj_[j] = s * a[j];
      }
    }
    const int len = n_ - f;
    lower_solve(Lh_.data() + static_cast<std::ptrdiff_t>(f) * n_ + f, n_, len, inv_diag_.data() + f,
                mj_.data() + f);
    const double b = s > 0 ? lo_[i] : -hi_[i];
    dj_ = b + mj_.tail(len).dot(v_.tail(len));
  }

  /// Appends mj_ (side s of constraint i, multiplier lam) to the working set
  /// and its Gram factorisation, or reports it linearly dependent; then pW_
  /// holds -(M_W M_W')^{-1} M_W mj_ (the coefficients with M_W' pW = -mj_).
  Append append(int i, int s, double lam) noexcept {
    const int k = k_;
    for (int e = 0; e < k; ++e) b_[e] = Mw_.row(e).dot(mj_);
    // z = L_W^{-1} b (unit lower), l = D^{-1} z, pivot = |m|^2 - z' D^{-1} z.
    double pivot = mj_.squaredNorm();
    const double mm = pivot;
    for (int e = 0; e < k; ++e) {
      double t = b_[e];
      for (int f = 0; f < e; ++f) t -= Lw_(e, f) * z_[f];
      z_[e] = t;
    }
    for (int e = 0; e < k; ++e) {
      b_[e] = z_[e] / Dw_[e];  // l
      pivot -= z_[e] * b_[e];
    }
    if (k == n_ || !(pivot > kDependentTol * mm)) {
      // pW = -L_W^{-T} l.
      for (int e = k - 1; e >= 0; --e) {
        double t = b_[e];
        for (int f = e + 1; f < k; ++f) t -= Lw_(f, e) * pW_[f];
        pW_[e] = t;
      }
      pW_.head(k) = -pW_.head(k);
      return Append::Dependent;
    }
    for (int e = 0; e < k; ++e) Lw_(k, e) = b_[e];
    Lw_(k, k) = 1.0;
    Dw_[k] = pivot;
    Mw_.row(k) = mj_.transpose();
    dW_[k] = dj_;
    lam_[k] = lam;
    idx_[k] = i;
    side_[k] = s;
    eq_[k] = lo_[i] == hi_[i];
    in_w_[i] = 1;
    ++k_;
    return Append::Added;
  }

  /// Removes entry r of the working set: rows and columns of L_W shift up,
  /// and the trailing block absorbs D_r l l' (l = the old column r below the
  /// diagonal) by the rank-one LDL' update of Gill, Golub, Murray, Saunders.
  void remove(int r) noexcept {
    const int k = k_;
    const int len = k - 1 - r;
    for (int e = 0; e < len; ++e) z_[e] = Lw_(r + 1 + e, r);
    double alpha = Dw_[r];
    in_w_[idx_[r]] = 0;
    for (int e = r + 1; e < k; ++e) {
      for (int f = 0; f < r; ++f) Lw_(e - 1, f) = Lw_(e, f);
      for (int f = r + 1; f < e; ++f) Lw_(e - 1, f - 1) = Lw_(e, f);
      Lw_(e - 1, e - 1) = 1.0;
      Dw_[e - 1] = Dw_[e];
      Mw_.row(e - 1) = Mw_.row(e);
      dW_[e - 1] = dW_[e];
      lam_[e - 1] = lam_[e];
      idx_[e - 1] = idx_[e];
      side_[e - 1] = side_[e];
      eq_[e - 1] = eq_[e];
    }
    --k_;
    // Rank-one update of the trailing block (indices r .. k-2) by alpha z z'.
    for (int j = 0; j < len; ++j) {
      const int jj = r + j;
      const double pj = z_[j];
      const double dbar = Dw_[jj] + alpha * pj * pj;
      const double beta = pj * alpha / dbar;
      alpha = Dw_[jj] * alpha / dbar;
      Dw_[jj] = dbar;
      for (int i = j + 1; i < len; ++i) {
        z_[i] -= pj * Lw_(r + i, jj);
        Lw_(r + i, jj) += beta * z_[i];
      }
    }
  }

  /// lam_star_ = (M_W M_W')^{-1} d_W, then up to two steps of iterative
  /// refinement on the residual d_W - M_W (M_W' lam_star) (O(|W| n) each):
  /// the Gram matrix squares the condition number of M_W, and hmpc's vertex-
  /// like working sets (|W| = n, tight bands, multipliers ~1e5) otherwise
  /// leave working rows off their bounds by more than the band width.
  void solve_eqp() noexcept {
    const int k = k_;
    gram_solve(dW_, lam_star_);
    for (int pass = 0; pass < 2; ++pass) {
      u_.setZero();
      for (int e = 0; e < k; ++e) u_.noalias() += lam_star_[e] * Mw_.row(e).transpose();
      double worst = 0.0;
      for (int e = 0; e < k; ++e) {
        res_[e] = dW_[e] - Mw_.row(e).dot(u_);
        worst = std::max(worst, std::abs(res_[e]) / (1.0 + std::abs(dW_[e])));
      }
      if (!(worst > 1e-14)) break;
      gram_solve(res_, delta_);
      lam_star_.head(k) += delta_.head(k);
    }
  }

  /// out = (L_W D_W L_W')^{-1} rhs (first k_ entries).
  void gram_solve(const Vector& rhs, Vector& out) const noexcept {
    const int k = k_;
    for (int e = 0; e < k; ++e) {
      double t = rhs[e];
      for (int f = 0; f < e; ++f) t -= Lw_(e, f) * out[f];
      out[e] = t;
    }
    for (int e = 0; e < k; ++e) out[e] /= Dw_[e];
    for (int e = k - 1; e >= 0; --e) {
      double t = out[e];
      for (int f = e + 1; f < k; ++f) t -= Lw_(f, e) * out[f];
      out[e] = t;
    }
  }

  /// x_ from the current (W, lambda): u = M_W' lambda, x = L^{-T} (u - v).
  void primal() noexcept {
    u_.setZero();
    for (int e = 0; e < k_; ++e) u_.noalias() += lam_[e] * Mw_.row(e).transpose();
    x_ = u_ - v_;
    lower_transpose_solve(Lh_.data(), n_, n_, inv_diag_.data(), x_.data());
  }

  /// a_row' x: a sparse row over its copy's entries, another over its
  /// nonzero range by Eigen's dot (vectorised with several accumulators,
  /// unlike a plain loop without -ffast-math).
  double row_dot(int row, const Vector& x) const noexcept {
    if (row < sparse_rows_) return sparse_dot(row, x);
    const int f = first_[row], len = last_[row] - f + 1;
    return p_->A.row(row).segment(f, len).dot(x.segment(f, len).transpose());
  }

  /// One step of iterative refinement in x-space: r = b_W - C_W x on the
  /// original working rows, lambda += G^{-1} r, x += L^{-T} M_W' G^{-1} r
  /// (the minimum-H-norm correction, which keeps H x + g = C_W' lambda).
  /// False when the working rows already hold to 1e-15 (1 + |b|).
  bool refine_primal() noexcept {
    const int k = k_;
    double worst = 0.0;
    for (int e = 0; e < k; ++e) {
      const int i = idx_[e], s = side_[e];
      double cx;
      if (i < n_) {
        cx = x_[i];
      } else {
        const int row = i - n_;
        cx = row_dot(row, x_);
      }
      const double bound = s > 0 ? lo_[i] : hi_[i];
      res_[e] = s * (bound - cx);
      worst = std::max(worst, std::abs(res_[e]) / (1.0 + std::abs(bound)));
    }
    if (!(worst > 1e-15)) return false;
    gram_solve(res_, delta_);
    lam_.head(k) += delta_.head(k);
    work_.setZero();
    for (int e = 0; e < k; ++e) work_.noalias() += delta_[e] * Mw_.row(e).transpose();
    lower_transpose_solve(Lh_.data(), n_, n_, inv_diag_.data(), work_.data());
    x_ += work_;
    return true;
  }

  /// The most violated constraint side outside W (violation / row norm), or
  /// false when x_ is feasible within tolerance.
  bool most_violated(int& jbest, int& sbest) const noexcept {
    double best = 0.0;
    jbest = -1;
    // The row norm (the scale of the violation) only for violated rows: most
    // rows are satisfied, so computing every norm would be wasted work.
    auto row_norm = [&](int i) {
      if (i < n_) return 1.0;
      const int row = i - n_;
      const int len = last_[row] - first_[row] + 1;
      return p_->A.row(row).segment(first_[row], len).norm();
    };
    auto consider = [&](int i, double ax) {
      const double lo = lo_[i], hi = hi_[i];
      if (ax < lo) {
        const double viol = lo - ax;
        if (viol > primal_tol_ * (1.0 + std::abs(lo))) {
          const double scaled = viol / row_norm(i);
          if (scaled > best) {
            best = scaled;
            jbest = i;
            sbest = 1;
          }
        }
      } else if (ax > hi) {
        const double viol = ax - hi;
        if (viol > primal_tol_ * (1.0 + std::abs(hi))) {
          const double scaled = viol / row_norm(i);
          if (scaled > best) {
            best = scaled;
            jbest = i;
            sbest = -1;
          }
        }
      }
    };
    for (int i = 0; i < n_; ++i)
      if (!in_w_[i]) consider(i, x_[i]);
    if (m_ == 0) return jbest >= 0;
    // The sparse rows by their copy; the others in one row-major GEMV:
    // about twice the flops of dots over each row's nonzero range, but
    // vectorised across rows, where m short dots spent most of their time
    // in loop overhead (docs/decisions.md).
    for (int row = 0; row < sparse_rows_; ++row) ax_[row] = sparse_dot(row, x_);
    if (sparse_rows_ < m_)
      ax_.tail(m_ - sparse_rows_).noalias() = p_->A.bottomRows(m_ - sparse_rows_) * x_;
    for (int row = 0; row < m_; ++row) {
      const int i = n_ + row;
      if (in_w_[i] || last_[row] < first_[row]) continue;
      if (!std::isfinite(lo_[i]) && !std::isfinite(hi_[i])) continue;
      consider(i, ax_[row]);
    }
    return jbest >= 0;
  }

  /// The dual active-set iterations from the current W (lambda = lam_).
  /// `changes` counts working-set changes after the warm-start re-entry.
  bool past_deadline() const noexcept {
    return deadline_ != std::chrono::steady_clock::time_point::max() &&
           std::chrono::steady_clock::now() >= deadline_;
  }

  QpStatus iterate(int& changes) noexcept {
    const int cap = settings_.max_iterations;
    for (;;) {
      if (k_ > 0) {
        solve_eqp();
        // Dual step towards lam_star while an inequality multiplier of it is
        // negative: stop at the first one reaching 0 and drop it.
        int block = -1;
        double tmin = std::numeric_limits<double>::infinity();
        for (int e = 0; e < k_; ++e) {
          if (eq_[e] || !(lam_star_[e] < 0.0)) continue;
          const double t = lam_[e] / (lam_[e] - lam_star_[e]);
          if (t < tmin) {
            tmin = t;
            block = e;
          }
        }
        if (block >= 0) {
          for (int e = 0; e < k_; ++e) lam_[e] += tmin * (lam_star_[e] - lam_[e]);
          remove(block);
          if (++changes >= cap) {
            primal();
            return QpStatus::MaxIterations;
          }
          continue;
        }
        lam_.head(k_) = lam_star_.head(k_);
      }
      primal();
      if (!x_.allFinite()) return QpStatus::NumericalError;
      int j, s;
      if (!most_violated(j, s)) {
        // x = L^{-T}(u - v) cancels when the multipliers are large: polish x
        // on the working rows themselves before accepting it (and scan
        // again only if that moved it).
        bool moved = false;
        for (int pass = 0; pass < 2 && refine_primal(); ++pass) moved = true;
        if (!moved || !most_violated(j, s)) {
          ax_valid_ = m_ > 0;
          return QpStatus::Solved;
        }
      }
      // The iteration cap, or the caller's deadline (set_deadline).
      if (changes >= cap || past_deadline()) return QpStatus::MaxIterations;
      make_row(j, s);
      double lam_j = 0.0;
      // A dependent new row: move lambda along (pW, 1), which keeps u and
      // raises the dual objective by (d_j - m_j'u) > 0 per unit, until an
      // inequality multiplier of W reaches 0; drop it and retry. No such
      // multiplier: the dual is unbounded, the primal infeasible.
      while (append(j, s, lam_j) == Append::Dependent) {
        int block = -1;
        double tmin = std::numeric_limits<double>::infinity();
        for (int e = 0; e < k_; ++e) {
          if (eq_[e] || !(pW_[e] < 0.0)) continue;
          const double t = lam_[e] / -pW_[e];
          if (t < tmin) {
            tmin = t;
            block = e;
          }
        }
        if (block < 0) return QpStatus::Infeasible;
        for (int e = 0; e < k_; ++e) lam_[e] += tmin * pW_[e];
        lam_j += tmin;
        remove(block);
        if (++changes >= cap) {
          primal();
          return QpStatus::MaxIterations;
        }
      }
      ++changes;
    }
  }

  QpStatus fail(QpResult& r, QpStatus s) noexcept {
    warm_ = false;
    r.status = s;
    return s;
  }

  QpSettings settings_;
  double primal_tol_ = kPrimalTol;
  const QpProblem* p_ = nullptr;
  Matrix Lh_;        // Cholesky factor L of H (lower triangle; the upper is stale)
  Vector inv_diag_;  // n: 1 / L(j, j)
  Vector v_, u_, x_, mj_, b_, z_, work_, lo_, hi_;
  Vector kkt_work_;    // n + m: finish_result's H x and A x
  mutable Vector ax_;  // m: A x of most_violated
  double dj_ = 0.0;
  RowMatrix Mw_;  // working-set rows in u-space (first k_ rows)
  Matrix Lw_;     // unit lower L_W of M_W M_W' = L_W D_W L_W'
  Vector Dw_, dW_, lam_, lam_star_, pW_, res_, delta_;
  std::vector<int> idx_, side_, prev_idx_, prev_side_, first_, last_;
  std::vector<char> eq_, in_w_;
  // CSR copy of A's leading sparse_rows_ rows (load_sparse_rows).
  std::vector<int> sp_start_, sp_col_;
  std::vector<double> sp_val_;
  int sparse_rows_ = 0;
  int k_ = 0, prev_k_ = 0;
  int cached_rows_ = 0;    // leading rows of A whose first_/last_ are valid
  bool ax_valid_ = false;  // ax_ = A x_ of the returned x (Solved)
  bool ready_ = false;
  bool warm_ = false;
};

}  // namespace

namespace detail {
std::unique_ptr<QpSolver> make_dual_active_set_solver() {
  return std::make_unique<DualActiveSetSolver>();
}
}  // namespace detail

}  // namespace hmpc
