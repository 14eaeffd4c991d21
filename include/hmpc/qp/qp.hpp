#pragma once
/// \file qp.hpp
/// Dense QP interface: settings / problem / result / solver.
///
///   min_x  1/2 x^T H x + g^T x
///   s.t.   lb  <= x   <= ub        (n box bounds)
///          lbA <= A x <= ubA       (m general constraints)
///
/// Dimensions are fixed at setup(); solve() never throws: numerical outcomes
/// are statuses. Equalities are rows with lbA == ubA.
///
/// Dual sign convention (qpOASES'), for every backend:
///   H x + g = A^T yA + yB,   y = [yB (n); yA (m)],
///   y_i > 0: the lower side of row i is active, y_i < 0: the upper side,
///   y_i = 0: inactive (an equality row may carry either sign).
///
/// Allocation: hmpc's own code in solve() allocates nothing (buffers are
/// sized in setup()). The ProxSuite and DualActiveSet backends' solve() are
/// allocation-free (asserted by tests/unit/qp). qpOASES 3.2 itself is NOT:
/// SQProblem::hotstart() allocates on every call (Bounds/Constraints copies
/// and re-inits in setupNewAuxiliaryQP, work vectors), init() more; this
/// cannot be fixed from outside the library (counts in docs/qp.md).
/// Sizes of hmpc's own QPs: n = N nv, m = 2n joint rows [+ 6N priority rows].
#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "hmpc/common.hpp"

namespace hmpc {

enum class QpStatus {
  Solved,          ///< optimal within tolerance
  MaxIterations,   ///< iteration or time cap reached; x is the last iterate
  Infeasible,      ///< constraints cannot be met
  NumericalError,  ///< solver failure, non-finite data
  NotSetup,        ///< solve() before setup(), or problem of the wrong size
};
const char* to_string(QpStatus s);

struct QpSettings {
  int max_iterations = 200;  ///< qpOASES: nWSR cap; ProxQP: max_iter; DualActiveSet: changes of W
  /// qpOASES CPU-time cap per solve; 0 = none (ProxQP, DualActiveSet: ignored)
  double max_time_s = 0.0;
  bool hot_start = true;  ///< reuse the previous working set / factorisation
  /// ProxQP eps_abs; DualActiveSet: primal tolerance min(1e-10, tolerance);
  /// qpOASES uses its own (docs/qp.md)
  double tolerance = 1e-9;
  /// Throws std::invalid_argument naming the field when out of range.
  void validate() const;
};

/// Problem data, sized at construction: H (n x n, symmetric), A (m x n,
/// row-major for qpOASES). Infinite bounds are allowed (+-1e20 or inf).
struct QpProblem {
  QpProblem() = default;
  QpProblem(int n, int m);
  int n() const { return static_cast<int>(g.size()); }
  int m() const { return static_cast<int>(lbA.size()); }
  RowMatrix H;
  Vector g, lb, ub;
  RowMatrix A;
  Vector lbA, ubA;
  /// Update hint (OSQP's "update only what changed"): rows [0, unchanged_rows)
  /// of A hold the same values as at the previous solve() on the same
  /// solver (the caller's promise; 0 = no promise, the default). The dual
  /// active set then reuses what it derived from those rows (their
  /// finiteness, nonzero ranges and its compressed copy of the sparse ones)
  /// instead of reading them again: a broken promise solves those rows as
  /// they were. The other backends ignore it. hmpc's levels: the joint
  /// rows, set once.
  int unchanged_rows = 0;
};

struct QpResult {
  Vector x;  ///< primal, size n
  Vector y;  ///< duals: [bounds (n); constraints (m)], qpOASES sign convention
  QpStatus status = QpStatus::NotSetup;
  int iterations = 0;
  double objective = 0.0;
};

/// QP backends:
///  - QpOases: qpOASES 3.2 SQProblem (primal active set, hot-started); the
///    paper's solver, kept to compare against.
///  - ProxSuite: ProxQP dense (augmented Lagrangian, warm-started).
///  - DualActiveSet: hmpc's own dual active-set solver, the controllers'
///    default (kDefaultQpBackend, control/controller.hpp; Goldfarb-Idnani family,
///    DAQP form: Cholesky H = R'R, constraints in u = R x + R^{-T} g, LDL' of
///    the working set's Gram matrix updated on every change), warm-started from
///    the previous optimal working set; allocation-free after setup().
///    Tolerances: a constraint side counts as violated when it is off by more
///    than min(1e-10, QpSettings::tolerance) * (1 + |bound|); a new row is
///    linearly dependent on the working set when its Gram pivot is below
///    1e-12 |R^{-T} c|^2. iterations = working-set changes (the re-entry of the
///    previous working set in a hot start is not counted). A Solved answer is
///    re-checked against the KKT conditions (1e-6 relative, as for qpOASES),
///    else NumericalError. MaxIterations: x is the primal point of the current
///    dual iterate, which may violate constraints; y its multipliers.
///    Infeasible: a violated row that is linearly dependent on the working set
///    with no multiplier able to decrease (dual unbounded).
enum class QpBackend { QpOases, ProxSuite, DualActiveSet };
const char* to_string(QpBackend b);
/// Inverse of to_string: "qpoases", "proxsuite", "dual_active_set"; throws
/// std::invalid_argument naming the accepted values otherwise.
QpBackend qp_backend_from_string(const std::string& name);

class QpSolver {
 public:
  virtual ~QpSolver() = default;
  /// Allocate for n variables and m general constraints.
  virtual void setup(int n, int m, const QpSettings& settings) = 0;
  /// Solve; hot-started from the previous solve when settings.hot_start and
  /// that solve returned Solved; after any other status the next solve is a
  /// cold start. Resizes nothing: `result` must have been sized by
  /// setup()/make_result() (else NotSetup). x and y are written for Solved and
  /// MaxIterations (last iterate) only; objective is 1/2 x'Hx + g'x of x.
  /// iterations: qpOASES working-set changes (nWSR), ProxQP outer iterations,
  /// DualActiveSet working-set changes after the warm-start re-entry.
  virtual QpStatus solve(const QpProblem& problem, QpResult& result) noexcept = 0;
  /// Forget the warm start (next solve is a cold start).
  virtual void reset() noexcept = 0;
  /// A wall-clock time (steady_clock) the next solves must end by: the
  /// dual active set checks it between working-set changes and returns
  /// MaxIterations with its last iterate once it has passed. The default,
  /// time_point::max(), is none; qpOASES and ProxSuite ignore it (their
  /// own caps: QpSettings).
  void set_deadline(std::chrono::steady_clock::time_point t) noexcept { deadline_ = t; }
  std::chrono::steady_clock::time_point deadline() const noexcept { return deadline_; }
  virtual QpBackend backend() const = 0;
  int n() const { return n_; }
  int m() const { return m_; }
  QpResult make_result() const;

 protected:
  int n_ = 0, m_ = 0;
  std::chrono::steady_clock::time_point deadline_ = std::chrono::steady_clock::time_point::max();
};

std::unique_ptr<QpSolver> make_qp_solver(QpBackend backend);

/// Makes one solver per QP a controller owns (for tests that inject faults,
/// or for a backend of the user's own).
using QpSolverFactory = std::function<std::unique_ptr<QpSolver>()>;

/// Bounds with |value| >= kQpInfinity are treated as absent (qpOASES' INFTY);
/// backends clamp +-inf to +-kQpInfinity.
inline constexpr double kQpInfinity = 1e20;

/// Pre-solve check of `problem` against dimensions (n, m) and of `result`'s
/// sizes (x: n, y: n + m), shared by the backends. Returns
///  - NotSetup:       n < 1, or any size mismatch;
///  - NumericalError: a non-finite entry in H, g or A, or a NaN bound;
///  - Infeasible:     some lb > ub or lbA > ubA (no point can satisfy them);
///  - Solved:         the data is fit to be handed to a solver.
/// Allocation-free, noexcept.
QpStatus check_qp_problem(const QpProblem& problem, const QpResult& result, int n, int m) noexcept;
/// The same with the finiteness of A checked on rows [first_A_row, m) only
/// (the others known finite from an earlier call).
QpStatus check_qp_problem(const QpProblem& problem, const QpResult& result, int n, int m,
                          int first_A_row) noexcept;

}  // namespace hmpc
