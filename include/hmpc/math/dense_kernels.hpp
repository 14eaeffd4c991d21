#pragma once
/// \file dense_kernels.hpp
/// The control loop's dense kernels on raw column-major storage: the
/// Cholesky factor, triangular solves with it, and a Gram update, shared by
/// the QP solver (qp) and the levels' cost (control); at hmpc's sizes
/// (n = 40..70) Eigen's blocked kernels spend more in packing and panel
/// logic than in arithmetic. Each is built twice, for baseline x86-64 and
/// with AVX2 + FMA, and the second runs where the CPU has both features:
/// every unit that includes Eigen must stay baseline x86-64
/// (docs/install.md, "Eigen's alignment"), so these read and write plain
/// arrays, no Eigen packets. None allocates or throws; none checks its
/// arguments (sizes >= 0, leading dimensions >= the sizes, no aliasing
/// between inputs and outputs are the caller's).

namespace hmpc {

/// The instruction sets the kernels are built for.
enum class KernelIsa { Baseline, Avx2Fma };
/// The best one this CPU runs (detected at load time).
KernelIsa supported_kernel_isa() noexcept;
/// The one the kernels run: supported_kernel_isa() unless set_kernel_isa()
/// chose the baseline.
KernelIsa active_kernel_isa() noexcept;
/// For tests and measurements, which compare the two builds: Baseline
/// forces the baseline build; Avx2Fma restores the supported one. Not for
/// use while another thread runs a kernel.
void set_kernel_isa(KernelIsa isa) noexcept;

/// In-place Cholesky a = L L' of the column-major n x n matrix `a`
/// (leading dimension n): the lower triangle is read and overwritten by L;
/// of the strict upper triangle, the entries inside the 4 x 4 blocks on
/// the diagonal are scratch (read and overwritten; their values, NaN
/// included, never reach L), the others are not touched. inv_diag (n)
/// receives 1 / L(j, j), which the solves below multiply by (a division on
/// their dependency chain costs several multiplications). False when a
/// pivot is not > 0 (not positive definite, or NaN).
bool cholesky_lower(double* a, int n, double* inv_diag) noexcept;

/// x <- L^{-1} x for the n x n lower-triangular L stored column-major at
/// `L` with leading dimension ld >= n (only its strict lower triangle is
/// read), inv_diag[j] = 1 / L(j, j) (cholesky_lower()'s), x of size n.
void lower_solve(const double* L, int ld, int n, const double* inv_diag, double* x) noexcept;

/// x <- L^{-T} x, L and inv_diag as in lower_solve().
void lower_transpose_solve(const double* L, int ld, int n, const double* inv_diag,
                           double* x) noexcept;

/// H(c1, c2) += sum_r G(r, c1) G(r, c2) for c2 <= c1 < cols: the lower
/// triangle of the leading cols x cols block of the column-major H (leading
/// dimension ldh) gains G' G, G row-major (rows x cols, leading dimension
/// ldg). Of the strict upper triangle only the entries inside the 4 x 4
/// blocks on the diagonal may change (they may gain their G' G entries
/// too); the rest is not touched.
void add_gram_lower(double* H, int ldh, const double* G, int ldg, int rows, int cols) noexcept;

}  // namespace hmpc
