#include "math/dense_kernels.hpp"

#include <cmath>
#include <cstddef>

namespace hmpc::detail {

// Function multiversioning: an AVX2+FMA clone of each kernel beside the
// baseline one, chosen at load time. GCC/Clang on x86-64 only (not under
// the address sanitizer, whose build runs the baseline clone); elsewhere
// one portable version.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && \
    !defined(__SANITIZE_ADDRESS__)
#define HMPC_CLONES __attribute__((target_clones("arch=haswell", "default")))
#else
#define HMPC_CLONES
#endif

// Loop-independence hint for the inner loops, for GCC (the project's
// compiler). Clang (the fuzz build) warns about GCC's pragma and, with its
// own assume_safety, that the loops cannot be vectorised: none.
#if defined(__GNUC__) && !defined(__clang__)
#define HMPC_IVDEP _Pragma("GCC ivdep")
#else
#define HMPC_IVDEP
#endif

namespace {
inline const double* column(const double* a, int ld, int j) {
  return a + static_cast<std::ptrdiff_t>(j) * ld;
}
}  // namespace

// Left-looking, four previous columns per pass over column j: column j is
// loaded and stored once per four, the four multipliers stay in registers.
HMPC_CLONES bool cholesky_lower(double* a, int n, double* inv_diag) noexcept {
  for (int j = 0; j < n; ++j) {
    double* cj = a + static_cast<std::ptrdiff_t>(j) * n;
    int k = 0;
    for (; k + 4 <= j; k += 4) {
      const double* c0 = column(a, n, k);
      const double* c1 = c0 + n;
      const double* c2 = c1 + n;
      const double* c3 = c2 + n;
      const double l0 = c0[j], l1 = c1[j], l2 = c2[j], l3 = c3[j];
      HMPC_IVDEP
      for (int i = j; i < n; ++i) cj[i] -= (l0 * c0[i] + l1 * c1[i]) + (l2 * c2[i] + l3 * c3[i]);
    }
    for (; k < j; ++k) {
      const double* ck = column(a, n, k);
      const double l = ck[j];
      HMPC_IVDEP
      for (int i = j; i < n; ++i) cj[i] -= l * ck[i];
    }
    const double d = cj[j];
    if (!(d > 0.0)) return false;
    const double s = std::sqrt(d);
    cj[j] = s;
    inv_diag[j] = 1.0 / s;
    HMPC_IVDEP
    for (int i = j + 1; i < n; ++i) cj[i] /= s;
  }
  return true;
}

// Column-oriented forward substitution, four columns per pass: their 4 x 4
// triangle first, then one contiguous update of the rest of x by all four.
HMPC_CLONES void lower_solve(const double* L, int ld, int n, const double* inv_diag,
                             double* __restrict x) noexcept {
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const double* c0 = column(L, ld, j);
    const double* c1 = c0 + ld;
    const double* c2 = c1 + ld;
    const double* c3 = c2 + ld;
    const double* d = inv_diag + j;
    const double x0 = x[j] * d[0];
    const double x1 = (x[j + 1] - c0[j + 1] * x0) * d[1];
    const double x2 = (x[j + 2] - c0[j + 2] * x0 - c1[j + 2] * x1) * d[2];
    const double x3 = (x[j + 3] - c0[j + 3] * x0 - c1[j + 3] * x1 - c2[j + 3] * x2) * d[3];
    x[j] = x0;
    x[j + 1] = x1;
    x[j + 2] = x2;
    x[j + 3] = x3;
    HMPC_IVDEP
    for (int i = j + 4; i < n; ++i) x[i] -= (x0 * c0[i] + x1 * c1[i]) + (x2 * c2[i] + x3 * c3[i]);
  }
  for (; j < n; ++j) {
    const double* cj = column(L, ld, j);
    const double xj = x[j] * inv_diag[j];
    x[j] = xj;
    HMPC_IVDEP
    for (int i = j + 1; i < n; ++i) x[i] -= xj * cj[i];
  }
}

// Backward substitution with L' (its rows are L's columns, contiguous):
// x_j = (x_j - L(j+1:n, j)' x(j+1:n)) / L(j, j), four columns per pass,
// their dots with the solved tail taken together in four-lane partial
// sums (which the compiler keeps in vector registers).
HMPC_CLONES void lower_transpose_solve(const double* L, int ld, int n, const double* inv_diag,
                                       double* __restrict x) noexcept {
  int j = n;
  for (; j >= 4; j -= 4) {
    const int j0 = j - 4;  // columns j0 .. j0 + 3; x(j..n) is solved
    const double* c0 = column(L, ld, j0);
    const double* c1 = c0 + ld;
    const double* c2 = c1 + ld;
    const double* c3 = c2 + ld;
    double s0[4] = {0, 0, 0, 0}, s1[4] = {0, 0, 0, 0}, s2[4] = {0, 0, 0, 0}, s3[4] = {0, 0, 0, 0};
    int i = j;
    for (; i + 4 <= n; i += 4)
      for (int l = 0; l < 4; ++l) {
        const double xi = x[i + l];
        s0[l] += c0[i + l] * xi;
        s1[l] += c1[i + l] * xi;
        s2[l] += c2[i + l] * xi;
        s3[l] += c3[i + l] * xi;
      }
    double t0 = (s0[0] + s0[1]) + (s0[2] + s0[3]);
    double t1 = (s1[0] + s1[1]) + (s1[2] + s1[3]);
    double t2 = (s2[0] + s2[1]) + (s2[2] + s2[3]);
    double t3 = (s3[0] + s3[1]) + (s3[2] + s3[3]);
    for (; i < n; ++i) {
      t0 += c0[i] * x[i];
      t1 += c1[i] * x[i];
      t2 += c2[i] * x[i];
      t3 += c3[i] * x[i];
    }
    const double* d = inv_diag + j0;
    const double x3 = (x[j0 + 3] - t3) * d[3];
    const double x2 = (x[j0 + 2] - t2 - c2[j0 + 3] * x3) * d[2];
    const double x1 = (x[j0 + 1] - t1 - c1[j0 + 2] * x2 - c1[j0 + 3] * x3) * d[1];
    const double x0 = (x[j0] - t0 - c0[j0 + 1] * x1 - c0[j0 + 2] * x2 - c0[j0 + 3] * x3) * d[0];
    x[j0] = x0;
    x[j0 + 1] = x1;
    x[j0 + 2] = x2;
    x[j0 + 3] = x3;
  }
  for (--j; j >= 0; --j) {
    const double* cj = column(L, ld, j);
    double t = x[j];
    for (int i = j + 1; i < n; ++i) t -= cj[i] * x[i];
    x[j] = t * inv_diag[j];
  }
}

// Four rows per pass, so each column of H is loaded and stored once per
// four rows, its inner loop contiguous in both. At a level's sizes (6 or 12
// rows, up to a few tens of columns) a general rank update spends more in
// packing and blocking than in arithmetic.
HMPC_CLONES void add_gram_lower(double* H, int ldh, const double* G, int ldg, int rows,
                                int cols) noexcept {
  int r = 0;
  for (; r + 4 <= rows; r += 4) {
    const double* __restrict g0 = G + static_cast<std::ptrdiff_t>(r) * ldg;
    const double* __restrict g1 = g0 + ldg;
    const double* __restrict g2 = g1 + ldg;
    const double* __restrict g3 = g2 + ldg;
    for (int c2 = 0; c2 < cols; ++c2) {
      const double s0 = g0[c2], s1 = g1[c2], s2 = g2[c2], s3 = g3[c2];
      double* __restrict hc = H + static_cast<std::ptrdiff_t>(c2) * ldh;
      for (int c1 = c2; c1 < cols; ++c1)
        hc[c1] += (s0 * g0[c1] + s1 * g1[c1]) + (s2 * g2[c1] + s3 * g3[c1]);
    }
  }
  for (; r + 2 <= rows; r += 2) {
    const double* __restrict g0 = G + static_cast<std::ptrdiff_t>(r) * ldg;
    const double* __restrict g1 = g0 + ldg;
    for (int c2 = 0; c2 < cols; ++c2) {
      const double s0 = g0[c2], s1 = g1[c2];
      double* __restrict hc = H + static_cast<std::ptrdiff_t>(c2) * ldh;
      for (int c1 = c2; c1 < cols; ++c1) hc[c1] += s0 * g0[c1] + s1 * g1[c1];
    }
  }
  for (; r < rows; ++r) {
    const double* __restrict g0 = G + static_cast<std::ptrdiff_t>(r) * ldg;
    for (int c2 = 0; c2 < cols; ++c2) {
      const double s0 = g0[c2];
      double* __restrict hc = H + static_cast<std::ptrdiff_t>(c2) * ldh;
      for (int c1 = c2; c1 < cols; ++c1) hc[c1] += s0 * g0[c1];
    }
  }
}

}  // namespace hmpc::detail
