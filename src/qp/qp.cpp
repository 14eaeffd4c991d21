#include "hmpc/qp/qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "qp/qp_internal.hpp"

namespace hmpc {

// Backend factories, defined in their own translation units so that the
// qpOASES and ProxSuite headers stay out of every other file.
namespace detail {
std::unique_ptr<QpSolver> make_qpoases_solver();
std::unique_ptr<QpSolver> make_proxsuite_solver();
std::unique_ptr<QpSolver> make_dual_active_set_solver();
}  // namespace detail

const char* to_string(QpStatus s) {
  switch (s) {
    case QpStatus::Solved:
      return "solved";
    case QpStatus::MaxIterations:
      return "max_iterations";
    case QpStatus::Infeasible:
      return "infeasible";
    case QpStatus::NumericalError:
      return "numerical_error";
    case QpStatus::NotSetup:
      return "not_setup";
  }
  return "unknown";
}

const char* to_string(QpBackend b) {
  switch (b) {
    case QpBackend::QpOases:
      return "qpoases";
    case QpBackend::ProxSuite:
      return "proxsuite";
    case QpBackend::DualActiveSet:
      return "dual_active_set";
  }
  return "unknown";
}

QpBackend qp_backend_from_string(const std::string& name) {
  for (QpBackend b : {QpBackend::QpOases, QpBackend::ProxSuite, QpBackend::DualActiveSet})
    if (name == to_string(b)) return b;
  throw std::invalid_argument("unknown QP backend '" + name +
                              "' (expected qpoases, proxsuite or dual_active_set)");
}

void QpSettings::validate() const {
  if (max_iterations < 1)
    throw std::invalid_argument("QpSettings.max_iterations must be >= 1, got " +
                                std::to_string(max_iterations));
  if (!std::isfinite(max_time_s) || max_time_s < 0.0)
    throw std::invalid_argument("QpSettings.max_time_s must be finite and >= 0, got " +
                                number_text(max_time_s));
  if (!std::isfinite(tolerance) || tolerance <= 0.0)
    throw std::invalid_argument("QpSettings.tolerance must be finite and > 0, got " +
                                number_text(tolerance));
}

QpProblem::QpProblem(int n, int m) {
  if (n < 1 || m < 0)
    throw std::invalid_argument("QpProblem: need n >= 1 and m >= 0, got n = " + std::to_string(n) +
                                ", m = " + std::to_string(m));
  constexpr double inf = std::numeric_limits<double>::infinity();
  H = RowMatrix::Zero(n, n);
  g = Vector::Zero(n);
  lb = Vector::Constant(n, -inf);
  ub = Vector::Constant(n, inf);
  A = RowMatrix::Zero(m, n);
  lbA = Vector::Constant(m, -inf);
  ubA = Vector::Constant(m, inf);
}

QpResult QpSolver::make_result() const {
  QpResult r;
  r.x = Vector::Zero(n_);
  r.y = Vector::Zero(n_ + m_);
  r.status = QpStatus::NotSetup;
  return r;
}

std::unique_ptr<QpSolver> make_qp_solver(QpBackend backend) {
  switch (backend) {
    case QpBackend::QpOases:
      return detail::make_qpoases_solver();
    case QpBackend::ProxSuite:
      return detail::make_proxsuite_solver();
    case QpBackend::DualActiveSet:
      return detail::make_dual_active_set_solver();
  }
  throw std::invalid_argument("make_qp_solver: unknown backend");
}

}  // namespace hmpc

namespace hmpc {
namespace {
bool any_nan(const Vector& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (std::isnan(v[i])) return true;
  return false;
}
/// True when every entry is finite. x * 0 is 0 for finite x and NaN for +-inf
/// or NaN, so one vectorised sum decides it (cheaper than Eigen's
/// allFinite(), which tests entry by entry).
template <class Derived>
bool all_finite(const Eigen::DenseBase<Derived>& v) {
  return !std::isnan((v.derived().array() * 0.0).sum());
}
bool any_inverted(const Vector& lo, const Vector& hi) {
  for (Eigen::Index i = 0; i < lo.size(); ++i)
    if (lo[i] > hi[i]) return true;
  return false;
}
}  // namespace

QpStatus check_qp_problem(const QpProblem& p, const QpResult& r, int n, int m) noexcept {
  return check_qp_problem(p, r, n, m, 0);
}

QpStatus check_qp_problem(const QpProblem& p, const QpResult& r, int n, int m,
                          int first_A_row) noexcept {
  if (n < 1 || m < 0) return QpStatus::NotSetup;
  if (p.H.rows() != n || p.H.cols() != n || p.g.size() != n || p.lb.size() != n ||
      p.ub.size() != n || p.A.rows() != m || (m > 0 && p.A.cols() != n) || p.lbA.size() != m ||
      p.ubA.size() != m)
    return QpStatus::NotSetup;
  if (r.x.size() != n || r.y.size() != n + m) return QpStatus::NotSetup;
  first_A_row = std::clamp(first_A_row, 0, m);
  if (!all_finite(p.H) || !all_finite(p.g) ||
      (first_A_row < m && !all_finite(p.A.bottomRows(m - first_A_row))))
    return QpStatus::NumericalError;
  if (any_nan(p.lb) || any_nan(p.ub) || any_nan(p.lbA) || any_nan(p.ubA))
    return QpStatus::NumericalError;
  if (any_inverted(p.lb, p.ub) || any_inverted(p.lbA, p.ubA)) return QpStatus::Infeasible;
  return QpStatus::Solved;
}

namespace detail {

namespace {
/// kkt_acceptable() with work = H x on entry (overwritten).
bool kkt_acceptable_hx(const QpProblem& p, const Vector& x, const Vector& y, Vector& work,
                       const Vector* ax_given = nullptr) noexcept {
  const int n = p.n(), m = p.m();
  auto stat = work.head(n);
  stat += p.g - y.head(n);
  // A' yA over the rows with a nonzero multiplier only (the active ones, a
  // fraction of the rows on hmpc's QPs) instead of a full A' y product.
  for (int i = 0; i < m; ++i)
    if (y[n + i] != 0.0) stat.noalias() -= y[n + i] * p.A.row(i).transpose();
  const double scale = 1.0 + p.g.lpNorm<Eigen::Infinity>() +
                       p.H.lpNorm<Eigen::Infinity>() * x.lpNorm<Eigen::Infinity>();
  if (!(stat.lpNorm<Eigen::Infinity>() <= 1e-6 * scale)) return false;
  for (int i = 0; i < n; ++i) {
    const double tol = 1e-6 * (1.0 + std::abs(x[i]));
    if (x[i] < p.lb[i] - tol || x[i] > p.ub[i] + tol) return false;
  }
  if (m == 0) return true;
  // A x in one product (row-major GEMV): several times cheaper than m dots.
  auto ax = work.tail(m);
  if (ax_given)
    ax = *ax_given;
  else
    ax.noalias() = p.A * x;
  for (int i = 0; i < m; ++i) {
    const double tol = 1e-6 * (1.0 + std::abs(ax[i]));
    if (ax[i] < p.lbA[i] - tol || ax[i] > p.ubA[i] + tol) return false;
  }
  return true;
}
}  // namespace

bool kkt_acceptable(const QpProblem& p, const Vector& x, const Vector& y, Vector& work) noexcept {
  work.head(p.n()).noalias() = p.H * x;
  return kkt_acceptable_hx(p, x, y, work);
}

QpStatus finish_result(const QpProblem& p, QpResult& r, QpStatus status, Vector& work,
                       bool check_kkt, const Vector* ax) noexcept {
  const bool has_iterate = status == QpStatus::Solved || status == QpStatus::MaxIterations;
  if (has_iterate && (!r.x.allFinite() || !r.y.allFinite())) status = QpStatus::NumericalError;
  if (status != QpStatus::Solved && status != QpStatus::MaxIterations) {
    r.status = status;
    return status;
  }
  // One H x serves the objective and the KKT check.
  work.head(p.n()).noalias() = p.H * r.x;
  const double objective = 0.5 * r.x.dot(work.head(p.n())) + p.g.dot(r.x);
  if (status == QpStatus::Solved && check_kkt && !kkt_acceptable_hx(p, r.x, r.y, work, ax))
    status = QpStatus::NumericalError;
  if (status == QpStatus::Solved || status == QpStatus::MaxIterations) r.objective = objective;
  r.status = status;
  return status;
}

}  // namespace detail
}  // namespace hmpc
