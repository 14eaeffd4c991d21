// qpOASES backend: one SQProblem (H and A change every control step) kept
// across solves so its working set and factorisations carry over.
#include <algorithm>
#include <cmath>
#include <qpOASES.hpp>
#include <vector>

#include "hmpc/qp/qp.hpp"
#include "qp/qp_internal.hpp"

namespace hmpc {
namespace {

// qpOASES::INFTY (1e20) is a plain const, not constexpr; kQpInfinity mirrors it.

/// SQProblem with read access to the current iterate, which qpOASES keeps in
/// protected members: after RET_MAX_NWSR_REACHED getPrimalSolution() refuses
/// (status is "performing homotopy"), but the contract returns the last iterate.
class SqProblem : public qpOASES::SQProblem {
 public:
  using qpOASES::SQProblem::SQProblem;
  const qpOASES::real_t* iterate_x() const { return x; }
  const qpOASES::real_t* iterate_y() const { return y; }
};

/// Option sets, chosen by measurement (docs/qp.md, "qpOASES options"):
///  - cold init(): setToDefault(). setToMPC()'s init (initial bounds
///    inactive, no ramping / flipping bounds) can return SUCCESSFUL_RETURN on
///    a point that is not a KKT point; with ST_LOWER it cycled to the nWSR cap
///    on a tiny QP. setToDefault() is reliable; setToReliable() is slower.
///  - hotstart(): setToMPC(): the same iterations as the default set, less
///    time per hot start, no failure seen, and every answer is still checked
///    by kkt_acceptable().
qpOASES::Options cold_options() {
  qpOASES::Options o;
  o.setToDefault();
  o.printLevel = qpOASES::PL_NONE;
  return o;
}
qpOASES::Options hot_options() {
  qpOASES::Options o;
  o.setToMPC();
  o.printLevel = qpOASES::PL_NONE;
  return o;
}

class QpOasesSolver final : public QpSolver {
 public:
  void setup(int n, int m, const QpSettings& settings) override {
    settings.validate();
    if (n < 1 || m < 0) throw std::invalid_argument("QpOasesSolver::setup: need n >= 1 and m >= 0");
    n_ = n;
    m_ = m;
    settings_ = settings;
    qp_ = std::make_unique<SqProblem>(n, m);
    cold_opts_ = cold_options();
    hot_opts_ = hot_options();
    qp_->setOptions(cold_opts_);
    hot_opts_set_ = false;
    // Own copies of the data: qpOASES keeps shallow pointers to H and A
    // between calls, so they must outlive the caller's QpProblem.
    H_ = RowMatrix::Zero(n, n);
    g_ = Vector::Zero(n);
    lb_ = Vector::Zero(n);
    ub_ = Vector::Zero(n);
    lbA_ = Vector::Zero(std::max(m, 1));
    ubA_ = Vector::Zero(std::max(m, 1));
    Hx_ = Vector::Zero(n + m);  // finish_result: H x, A x
    // Matrix wrappers made once: passing raw arrays to init()/hotstart()
    // would make qpOASES new/delete a wrapper object on every call.
    Hm_ = std::make_unique<qpOASES::SymDenseMat>(n, n, n, H_.data());
    // A as row-compressed sparse: hmpc's constraint rows are mostly zeros
    // (joint rows: k identity entries; priority rows: block lower-triangular),
    // so qpOASES's dense A products would be mostly multiplications by zero.
    // The arrays have room for a dense A; the pattern is refilled every solve.
    a_row_.assign(static_cast<std::size_t>(std::max(m, 1)) + 1, 0);
    a_col_.assign(static_cast<std::size_t>(std::max(m, 1)) * n, 0);
    a_val_.assign(static_cast<std::size_t>(std::max(m, 1)) * n, 0.0);
    Am_ = std::make_unique<qpOASES::SparseMatrixRow>(m, n, a_row_.data(), a_col_.data(),
                                                     a_val_.data());
    Am_->doNotFreeMemory();
    warm_ = false;
  }

  QpStatus solve(const QpProblem& p, QpResult& r) noexcept override {
    r.iterations = 0;
    if (!qp_) return finish(r, QpStatus::NotSetup);
    const QpStatus pre = check_qp_problem(p, r, n_, m_);
    if (pre != QpStatus::Solved) return finish(r, pre);

    H_ = p.H;
    g_ = p.g;
    clamp_into(p.lb, lb_);
    clamp_into(p.ub, ub_);
    if (m_ > 0) {
      compress_rows(p.A);
      clamp_into(p.lbA, lbA_);
      clamp_into(p.ubA, ubA_);
    }
    const double* lbA = m_ > 0 ? lbA_.data() : nullptr;
    const double* ubA = m_ > 0 ? ubA_.data() : nullptr;

    qpOASES::int_t nwsr = settings_.max_iterations;
    qpOASES::real_t cpu = settings_.max_time_s;
    qpOASES::real_t* cpu_ptr = settings_.max_time_s > 0.0 ? &cpu : nullptr;
    qpOASES::returnValue ret;
    if (settings_.hot_start && warm_) {
      if (!hot_opts_set_) qp_->setOptions(hot_opts_);
      hot_opts_set_ = true;
      ret = qp_->hotstart(Hm_.get(), g_.data(), Am_.get(), lb_.data(), ub_.data(), lbA, ubA, nwsr,
                          cpu_ptr);
    } else {
      // init() resets an already initialised problem itself.
      if (hot_opts_set_) qp_->setOptions(cold_opts_);
      hot_opts_set_ = false;
      ret = qp_->init(Hm_.get(), g_.data(), Am_.get(), lb_.data(), ub_.data(), lbA, ubA, nwsr,
                      cpu_ptr);
    }
    r.iterations = static_cast<int>(nwsr);

    QpStatus status;
    switch (ret) {
      case qpOASES::SUCCESSFUL_RETURN:
        status = QpStatus::Solved;
        break;
      case qpOASES::RET_MAX_NWSR_REACHED:
        status = QpStatus::MaxIterations;
        break;
      case qpOASES::RET_INIT_FAILED_INFEASIBILITY:
      case qpOASES::RET_HOTSTART_STOPPED_INFEASIBILITY:
      case qpOASES::RET_QP_INFEASIBLE:
        status = QpStatus::Infeasible;
        break;
      default:
        status = QpStatus::NumericalError;
        break;
    }
    if (status == QpStatus::Solved) {
      qp_->getPrimalSolution(r.x.data());
      qp_->getDualSolution(r.y.data());
    } else if (status == QpStatus::MaxIterations) {
      r.x = Eigen::Map<const Vector>(qp_->iterate_x(), n_);
      r.y = Eigen::Map<const Vector>(qp_->iterate_y(), n_ + m_);
    }
    // qpOASES has been seen to report success on a wrong point: the answer
    // is checked against the KKT conditions before the loop may act on it.
    status = detail::finish_result(p, r, status, Hx_, /*check_kkt=*/true);
    // Only an optimal working set is a trustworthy start for the next step.
    warm_ = status == QpStatus::Solved;
    return finish(r, status);
  }

  void reset() noexcept override { warm_ = false; }
  QpBackend backend() const override { return QpBackend::QpOases; }

 private:
  /// Row-compressed copy of A's nonzeros into the arrays Am_ points to.
  void compress_rows(const RowMatrix& A) noexcept {
    qpOASES::sparse_int_t nnz = 0;
    for (int i = 0; i < m_; ++i) {
      a_row_[i] = nnz;
      const double* row = A.data() + static_cast<std::ptrdiff_t>(i) * n_;
      for (int j = 0; j < n_; ++j)
        if (row[j] != 0.0) {
          a_col_[nnz] = j;
          a_val_[nnz] = row[j];
          ++nnz;
        }
    }
    a_row_[m_] = nnz;
  }

  static void clamp_into(const Vector& src, Vector& dst) noexcept {
    for (Eigen::Index i = 0; i < src.size(); ++i)
      dst[i] = std::clamp(src[i], -qpOASES::INFTY, qpOASES::INFTY);
  }
  QpStatus finish(QpResult& r, QpStatus s) noexcept {
    if (s != QpStatus::Solved && s != QpStatus::MaxIterations) warm_ = false;
    r.status = s;
    return s;
  }

  QpSettings settings_;
  std::unique_ptr<SqProblem> qp_;
  std::unique_ptr<qpOASES::SymDenseMat> Hm_;
  std::unique_ptr<qpOASES::SparseMatrixRow> Am_;
  std::vector<qpOASES::sparse_int_t> a_row_, a_col_;
  std::vector<double> a_val_;
  RowMatrix H_;
  Vector g_, lb_, ub_, lbA_, ubA_, Hx_;
  qpOASES::Options cold_opts_, hot_opts_;
  bool hot_opts_set_ = false;
  bool warm_ = false;
};

}  // namespace

namespace detail {
std::unique_ptr<QpSolver> make_qpoases_solver() { return std::make_unique<QpOasesSolver>(); }
}  // namespace detail

}  // namespace hmpc
