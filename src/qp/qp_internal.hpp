#pragma once
// Private helpers shared by the QP backends (src/qp/*.cpp only).
#include "hmpc/qp/qp.hpp"

namespace hmpc::detail {

/// Independent acceptance test of a "successful" answer (O(n^2 + m n), no
/// allocation): stationarity H x + g - A^T yA - yB and primal feasibility,
/// both relative to the data's scale (1e-6). `work` must have size n + m
/// (H x, then A x).
bool kkt_acceptable(const QpProblem& p, const Vector& x, const Vector& y, Vector& work) noexcept;

/// The common tail of every backend's solve(), called after the backend has
/// written r.x and r.y (for Solved / MaxIterations): a non-finite x or y
/// turns the status into NumericalError; with `check_kkt`, so does a Solved
/// answer that fails kkt_acceptable(); for Solved / MaxIterations the
/// objective 1/2 x'Hx + g'x is written. Sets r.status and returns it.
/// `work` must have size n + m. `ax`, when given, is A r.x already computed
/// by the backend (size m): the check then reuses it. Allocation-free.
QpStatus finish_result(const QpProblem& p, QpResult& r, QpStatus status, Vector& work,
                       bool check_kkt, const Vector* ax = nullptr) noexcept;

}  // namespace hmpc::detail
