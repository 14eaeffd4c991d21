// ProxSuite (ProxQP dense) backend: the same QP with the box handled by
// ProxQP's own box-constraint support (no identity rows added to A).
#include <algorithm>
#include <cmath>
#include <proxsuite/proxqp/dense/dense.hpp>

#include "hmpc/qp/qp.hpp"
#include "qp/qp_internal.hpp"

namespace hmpc {
namespace {

namespace pq = proxsuite::proxqp;

class ProxSuiteSolver final : public QpSolver {
 public:
  void setup(int n, int m, const QpSettings& settings) override {
    settings.validate();
    if (n < 1 || m < 0)
      throw std::invalid_argument("ProxSuiteSolver::setup: need n >= 1 and m >= 0");
    n_ = n;
    m_ = m;
    settings_ = settings;
    // n_eq = 0: equalities are two-sided inequalities with lbA == ubA.
    qp_ = std::make_unique<pq::dense::QP<double>>(n, 0, m, /*box_constraints=*/true);
    qp_->settings.eps_abs = settings.tolerance;
    qp_->settings.eps_rel = 0.0;
    qp_->settings.max_iter = settings.max_iterations;
    qp_->settings.verbose = false;
    qp_->settings.compute_timings = false;
    lb_ = Vector::Zero(n);
    ub_ = Vector::Zero(n);
    lbA_ = Vector::Zero(m);
    ubA_ = Vector::Zero(m);
    Hx_ = Vector::Zero(n + m);  // finish_result: H x, A x
    initialised_ = false;
    warm_ = false;
  }

  QpStatus solve(const QpProblem& p, QpResult& r) noexcept override {
    r.iterations = 0;
    if (!qp_) return finish(r, QpStatus::NotSetup);
    const QpStatus pre = check_qp_problem(p, r, n_, m_);
    if (pre != QpStatus::Solved) return finish(r, pre);
    clamp_into(p.lb, lb_);
    clamp_into(p.ub, ub_);
    clamp_into(p.lbA, lbA_);
    clamp_into(p.ubA, ubA_);

    QpStatus status;
    try {
      const bool hot = settings_.hot_start && warm_;
      iterations_ = 0;
      status = run(p, hot);
      // ProxQP's infeasibility test can misfire after a warm start (feasible
      // QPs reported PRIMAL_INFEASIBLE after a few iterations; docs/qp.md).
      // A warm-started "infeasible" is therefore confirmed by a cold solve
      // before it is reported.
      if (hot && status == QpStatus::Infeasible) status = run(p, false);
      const auto& res = qp_->results;
      if (status == QpStatus::Solved || status == QpStatus::MaxIterations) {
        r.x = res.x;
        // ProxQP: H x + g + C^T z_in + z_box = 0 (z > 0 at an upper bound).
        // qpOASES (our convention): H x + g = A^T y_A + y_B, so y = -z, and
        // qpOASES orders [bounds; constraints] while ProxQP has [in; box].
        r.y.head(n_) = -res.z.tail(n_);
        r.y.tail(m_) = -res.z.head(m_);
      }
      r.iterations = iterations_;
    } catch (...) {
      // ProxSuite reports size/argument problems by exception; check_qp_problem
      // should have caught them, but solve() must not throw.
      status = QpStatus::NumericalError;
    }
    status = detail::finish_result(p, r, status, Hx_, /*check_kkt=*/false);
    warm_ = status == QpStatus::Solved;
    return finish(r, status);
  }

  void reset() noexcept override { warm_ = false; }
  QpBackend backend() const override { return QpBackend::ProxSuite; }

 private:
  /// One ProxQP solve, warm (update + previous result) or cold (init).
  /// Adds its outer iterations to iterations_ (reset per solve()).
  QpStatus run(const QpProblem& p, bool hot) {
    qp_->settings.initial_guess = hot ? pq::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT
                                      : pq::InitialGuessStatus::NO_INITIAL_GUESS;
    // MatRef is row-major in ProxSuite: the RowMatrix data maps directly.
    if (!initialised_ || !hot) {
      qp_->init(p.H, p.g, proxsuite::nullopt, proxsuite::nullopt, p.A, lbA_, ubA_, lb_, ub_);
      initialised_ = true;
    } else {
      qp_->update(p.H, p.g, proxsuite::nullopt, proxsuite::nullopt, p.A, lbA_, ubA_, lb_, ub_);
    }
    qp_->solve();
    const auto& info = qp_->results.info;
    iterations_ += static_cast<int>(info.iter_ext);
    switch (info.status) {
      case pq::QPSolverOutput::PROXQP_SOLVED:
        return QpStatus::Solved;
      case pq::QPSolverOutput::PROXQP_MAX_ITER_REACHED:
        return QpStatus::MaxIterations;
      case pq::QPSolverOutput::PROXQP_PRIMAL_INFEASIBLE:
      case pq::QPSolverOutput::PROXQP_DUAL_INFEASIBLE:
      case pq::QPSolverOutput::PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE:
        return QpStatus::Infeasible;
      default:
        return QpStatus::NumericalError;
    }
  }

  static void clamp_into(const Vector& src, Vector& dst) noexcept {
    for (Eigen::Index i = 0; i < src.size(); ++i)
      dst[i] = std::clamp(src[i], -kQpInfinity, kQpInfinity);
  }
  QpStatus finish(QpResult& r, QpStatus s) noexcept {
    if (s != QpStatus::Solved) warm_ = false;
    r.status = s;
    return s;
  }

  QpSettings settings_;
  std::unique_ptr<pq::dense::QP<double>> qp_;
  Vector lb_, ub_, lbA_, ubA_, Hx_;
  bool initialised_ = false;
  bool warm_ = false;
  int iterations_ = 0;
};

}  // namespace

namespace detail {
std::unique_ptr<QpSolver> make_proxsuite_solver() { return std::make_unique<ProxSuiteSolver>(); }
}  // namespace detail

}  // namespace hmpc
