#include "hmpc/math/dense_kernels.hpp"

#include <atomic>
#include <cmath>
#include <cstddef>

namespace hmpc {

// Two builds of every kernel: baseline x86-64 (SSE2) and AVX2 + FMA (the
// `target` attribute on the variant only; the unit stays baseline), the
// second chosen when the CPU reports both features. Dispatched here by
// feature, not by GCC's target_clones("arch=haswell"), whose resolver
// tests the CPU model and never picks the clone on an AMD CPU that has
// every Haswell feature. GCC/Clang on x86-64 only; elsewhere the
// baseline build alone.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define HMPC_KERNEL_DISPATCH 1
#define HMPC_AVX2_FMA __attribute__((target("avx2,fma")))
#else
#define HMPC_KERNEL_DISPATCH 0
#endif

// The bodies are inlined into each variant, which compiles them for its
// own instruction set.
#define HMPC_INLINE inline __attribute__((always_inline))

// Loop-independence hint for the inner loops, for GCC (the project's
// compiler). Clang (the fuzz build) warns about GCC's pragma and, with its
// own assume_safety, that the loops cannot be vectorised: none.
#if defined(__GNUC__) && !defined(__clang__)
#define HMPC_IVDEP _Pragma("GCC ivdep")
#else
#define HMPC_IVDEP
#endif

namespace {

KernelIsa detect_isa() noexcept {
#if HMPC_KERNEL_DISPATCH
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return KernelIsa::Avx2Fma;
#endif
  return KernelIsa::Baseline;
}

// Detected on first use (a kernel called from another unit's static
// constructor sees the CPU's build too); g_baseline is constant-
// initialised, set_kernel_isa(Baseline) holds whenever it is called.
KernelIsa supported_isa() noexcept {
  static const KernelIsa isa = detect_isa();
  return isa;
}
std::atomic<bool> g_baseline{false};

inline bool use_avx2() noexcept {
  return HMPC_KERNEL_DISPATCH && !g_baseline.load(std::memory_order_relaxed) &&
         supported_isa() == KernelIsa::Avx2Fma;
}

HMPC_INLINE const double* column(const double* a, int ld, int j) {
  return a + static_cast<std::ptrdiff_t>(j) * ld;
}

// Four-wide columns of doubles, loaded and stored at any alignment (8 is
// a double's): GCC/Clang vector extensions, one ymm register in the AVX2
// build, two xmm registers in the baseline one.
typedef double v4 __attribute__((vector_size(32), aligned(8), may_alias));
#define HMPC_LOAD4(p) (*reinterpret_cast<const v4*>(p))
#define HMPC_STORE4(p, v) (*reinterpret_cast<v4*>(p) = (v))

#if HMPC_KERNEL_DISPATCH
// The AVX2 build: left-looking by panels of four columns. The update of a
// panel by every column before it is register-blocked: a tile of 8 rows
// (or 4 at the end) by the panel's 4 columns stays in registers while the
// previous columns stream past it, one load of a column and four
// broadcasts per tile of multiply-adds. The panel itself is then factored
// column by column. The update also writes the strict upper triangle
// inside the panel's 4 x 4 diagonal block (scratch); the rest of the
// upper triangle is neither read nor written.
HMPC_INLINE bool cholesky_blocked(double* a, int n, double* inv_diag) noexcept {
  for (int J = 0; J < n; J += 4) {
    const int w = n - J < 4 ? n - J : 4;
    double* p0 = a + static_cast<std::ptrdiff_t>(J) * n;  // the panel's first column
    if (J > 0) {
      if (w == 4) {
        double* p1 = p0 + n;
        double* p2 = p1 + n;
        double* p3 = p2 + n;
        int i = J;
        for (; i + 8 <= n; i += 8) {
          v4 x0 = HMPC_LOAD4(p0 + i), x1 = HMPC_LOAD4(p1 + i), x2 = HMPC_LOAD4(p2 + i),
             x3 = HMPC_LOAD4(p3 + i);
          v4 y0 = HMPC_LOAD4(p0 + i + 4), y1 = HMPC_LOAD4(p1 + i + 4), y2 = HMPC_LOAD4(p2 + i + 4),
             y3 = HMPC_LOAD4(p3 + i + 4);
          for (int k = 0; k < J; ++k) {
            const double* ck = column(a, n, k);
            const v4 l = HMPC_LOAD4(ck + i), m = HMPC_LOAD4(ck + i + 4);
            const double s0 = ck[J], s1 = ck[J + 1], s2 = ck[J + 2], s3 = ck[J + 3];
            x0 -= l * s0;
            x1 -= l * s1;
            x2 -= l * s2;
            x3 -= l * s3;
            y0 -= m * s0;
            y1 -= m * s1;
            y2 -= m * s2;
            y3 -= m * s3;
          }
          HMPC_STORE4(p0 + i, x0);
          HMPC_STORE4(p1 + i, x1);
          HMPC_STORE4(p2 + i, x2);
          HMPC_STORE4(p3 + i, x3);
          HMPC_STORE4(p0 + i + 4, y0);
          HMPC_STORE4(p1 + i + 4, y1);
          HMPC_STORE4(p2 + i + 4, y2);
          HMPC_STORE4(p3 + i + 4, y3);
        }
        for (; i + 4 <= n; i += 4) {
          v4 x0 = HMPC_LOAD4(p0 + i), x1 = HMPC_LOAD4(p1 + i), x2 = HMPC_LOAD4(p2 + i),
             x3 = HMPC_LOAD4(p3 + i);
          for (int k = 0; k < J; ++k) {
            const double* ck = column(a, n, k);
            const v4 l = HMPC_LOAD4(ck + i);
            x0 -= l * ck[J];
            x1 -= l * ck[J + 1];
            x2 -= l * ck[J + 2];
            x3 -= l * ck[J + 3];
          }
          HMPC_STORE4(p0 + i, x0);
          HMPC_STORE4(p1 + i, x1);
          HMPC_STORE4(p2 + i, x2);
          HMPC_STORE4(p3 + i, x3);
        }
        for (; i < n; ++i)
          for (int c = 0; c < 4; ++c) {
            double t = p0[static_cast<std::ptrdiff_t>(c) * n + i];
            for (int k = 0; k < J; ++k) {
              const double* ck = column(a, n, k);
              t -= ck[i] * ck[J + c];
            }
            p0[static_cast<std::ptrdiff_t>(c) * n + i] = t;
          }
      } else {
        // The last, narrower panel: its rows are at most three.
        for (int c = 0; c < w; ++c)
          for (int i = J + c; i < n; ++i) {
            double t = p0[static_cast<std::ptrdiff_t>(c) * n + i];
            for (int k = 0; k < J; ++k) {
              const double* ck = column(a, n, k);
              t -= ck[i] * ck[J + c];
            }
            p0[static_cast<std::ptrdiff_t>(c) * n + i] = t;
          }
      }
    }
    // The panel: column j = J + c less the panel's columns before it.
    for (int c = 0; c < w; ++c) {
      const int j = J + c;
      double* cj = a + static_cast<std::ptrdiff_t>(j) * n;
      for (int e = 0; e < c; ++e) {
        const double* ce = column(a, n, J + e);
        const double l = ce[j];
        HMPC_IVDEP
        for (int i = j; i < n; ++i) cj[i] -= l * ce[i];
      }
      const double d = cj[j];
      if (!(d > 0.0)) return false;
      const double s = std::sqrt(d);
      cj[j] = s;
      inv_diag[j] = 1.0 / s;
      HMPC_IVDEP
      for (int i = j + 1; i < n; ++i) cj[i] /= s;
    }
  }
  return true;
}

#endif  // HMPC_KERNEL_DISPATCH

// The baseline build: left-looking, four previous columns per pass over
// column j (column j is loaded and stored once per four, the four
// multipliers stay in registers), whose inner loops the compiler
// vectorises; the register-blocked form above needs twice the registers
// SSE2 has and spills.
HMPC_INLINE bool cholesky_simple(double* a, int n, double* inv_diag) noexcept {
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
    const double sq = std::sqrt(d);
    cj[j] = sq;
    inv_diag[j] = 1.0 / sq;
    HMPC_IVDEP
    for (int i = j + 1; i < n; ++i) cj[i] /= sq;
  }
  return true;
}

// Column-oriented forward substitution, four columns per pass: their 4 x 4
// triangle first, then one contiguous update of the rest of x by all four.
HMPC_INLINE void lower_solve_impl(const double* L, int ld, int n, const double* inv_diag,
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
// their dots with the solved tail taken together: in the AVX2 build in
// one four-lane accumulator per column (Vector), in the baseline one in
// scalar sums.
template <bool Vector>
HMPC_INLINE void lower_transpose_solve_impl(const double* L, int ld, int n, const double* inv_diag,
                                            double* __restrict x) noexcept {
  int j = n;
  for (; j >= 4; j -= 4) {
    const int j0 = j - 4;  // columns j0 .. j0 + 3; x(j..n) is solved
    const double* c0 = column(L, ld, j0);
    const double* c1 = c0 + ld;
    const double* c2 = c1 + ld;
    const double* c3 = c2 + ld;
    double t0 = 0, t1 = 0, t2 = 0, t3 = 0;
    int i = j;
    if constexpr (Vector) {
      v4 a0 = {0, 0, 0, 0}, a1 = a0, a2 = a0, a3 = a0;
      for (; i + 4 <= n; i += 4) {
        const v4 xv = HMPC_LOAD4(x + i);
        a0 += HMPC_LOAD4(c0 + i) * xv;
        a1 += HMPC_LOAD4(c1 + i) * xv;
        a2 += HMPC_LOAD4(c2 + i) * xv;
        a3 += HMPC_LOAD4(c3 + i) * xv;
      }
      t0 = (a0[0] + a0[1]) + (a0[2] + a0[3]);
      t1 = (a1[0] + a1[1]) + (a1[2] + a1[3]);
      t2 = (a2[0] + a2[1]) + (a2[2] + a2[3]);
      t3 = (a3[0] + a3[1]) + (a3[2] + a3[3]);
    }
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

#if HMPC_KERNEL_DISPATCH
// The AVX2 build of the Gram update: tiles of 8 (or 4) rows c1 by 4
// columns c2 of H held in registers while the rows of G stream past, per
// row of G one or two loads of G(r, c1..) and four broadcasts of
// G(r, c2..) for 8 or 16 multiply-adds. The tiles on the diagonal also
// write H's strict upper triangle inside their 4 x 4 diagonal block (with
// G'G's own, symmetric, entries); columns and rows past the last multiple
// of 4 are done one at a time.
HMPC_INLINE void add_gram_lower_blocked(double* H, int ldh, const double* G, int ldg, int rows,
                                        int cols) noexcept {
  auto grow = [G, ldg](int r) { return G + static_cast<std::ptrdiff_t>(r) * ldg; };
  int c2 = 0;
  for (; c2 + 4 <= cols; c2 += 4) {
    double* h0 = H + static_cast<std::ptrdiff_t>(c2) * ldh;
    double* h1 = h0 + ldh;
    double* h2 = h1 + ldh;
    double* h3 = h2 + ldh;
    int c1 = c2;
    for (; c1 + 8 <= cols; c1 += 8) {
      v4 x0 = HMPC_LOAD4(h0 + c1), x1 = HMPC_LOAD4(h1 + c1), x2 = HMPC_LOAD4(h2 + c1),
         x3 = HMPC_LOAD4(h3 + c1);
      v4 y0 = HMPC_LOAD4(h0 + c1 + 4), y1 = HMPC_LOAD4(h1 + c1 + 4), y2 = HMPC_LOAD4(h2 + c1 + 4),
         y3 = HMPC_LOAD4(h3 + c1 + 4);
      for (int r = 0; r < rows; ++r) {
        const double* g = grow(r);
        const v4 l = HMPC_LOAD4(g + c1), m = HMPC_LOAD4(g + c1 + 4);
        const double s0 = g[c2], s1 = g[c2 + 1], s2 = g[c2 + 2], s3 = g[c2 + 3];
        x0 += l * s0;
        x1 += l * s1;
        x2 += l * s2;
        x3 += l * s3;
        y0 += m * s0;
        y1 += m * s1;
        y2 += m * s2;
        y3 += m * s3;
      }
      HMPC_STORE4(h0 + c1, x0);
      HMPC_STORE4(h1 + c1, x1);
      HMPC_STORE4(h2 + c1, x2);
      HMPC_STORE4(h3 + c1, x3);
      HMPC_STORE4(h0 + c1 + 4, y0);
      HMPC_STORE4(h1 + c1 + 4, y1);
      HMPC_STORE4(h2 + c1 + 4, y2);
      HMPC_STORE4(h3 + c1 + 4, y3);
    }
    for (; c1 + 4 <= cols; c1 += 4) {
      v4 x0 = HMPC_LOAD4(h0 + c1), x1 = HMPC_LOAD4(h1 + c1), x2 = HMPC_LOAD4(h2 + c1),
         x3 = HMPC_LOAD4(h3 + c1);
      for (int r = 0; r < rows; ++r) {
        const double* g = grow(r);
        const v4 l = HMPC_LOAD4(g + c1);
        x0 += l * g[c2];
        x1 += l * g[c2 + 1];
        x2 += l * g[c2 + 2];
        x3 += l * g[c2 + 3];
      }
      HMPC_STORE4(h0 + c1, x0);
      HMPC_STORE4(h1 + c1, x1);
      HMPC_STORE4(h2 + c1, x2);
      HMPC_STORE4(h3 + c1, x3);
    }
    for (; c1 < cols; ++c1) {
      double t0 = 0, t1 = 0, t2 = 0, t3 = 0;
      for (int r = 0; r < rows; ++r) {
        const double* g = grow(r);
        t0 += g[c1] * g[c2];
        t1 += g[c1] * g[c2 + 1];
        t2 += g[c1] * g[c2 + 2];
        t3 += g[c1] * g[c2 + 3];
      }
      h0[c1] += t0;
      h1[c1] += t1;
      h2[c1] += t2;
      h3[c1] += t3;
    }
  }
  for (; c2 < cols; ++c2) {
    double* hc = H + static_cast<std::ptrdiff_t>(c2) * ldh;
    for (int c1 = c2; c1 < cols; ++c1) {
      double t = 0;
      for (int r = 0; r < rows; ++r) t += grow(r)[c1] * grow(r)[c2];
      hc[c1] += t;
    }
  }
}

#endif  // HMPC_KERNEL_DISPATCH

// The baseline build: four rows per pass, so each column of H is loaded and stored once per
// four rows, its inner loop contiguous in both. At a level's sizes (6 or 12
// rows, up to a few tens of columns) a general rank update spends more in
// packing and blocking than in arithmetic.
HMPC_INLINE void add_gram_lower_impl(double* H, int ldh, const double* G, int ldg, int rows,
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

}  // namespace

KernelIsa supported_kernel_isa() noexcept { return supported_isa(); }
KernelIsa active_kernel_isa() noexcept {
  return use_avx2() ? KernelIsa::Avx2Fma : KernelIsa::Baseline;
}
void set_kernel_isa(KernelIsa isa) noexcept {
  g_baseline.store(isa == KernelIsa::Baseline, std::memory_order_relaxed);
}

#if HMPC_KERNEL_DISPATCH
namespace {
HMPC_AVX2_FMA bool cholesky_avx2(double* a, int n, double* inv_diag) noexcept {
  return cholesky_blocked(a, n, inv_diag);
}
HMPC_AVX2_FMA void lower_solve_avx2(const double* L, int ld, int n, const double* inv_diag,
                                    double* x) noexcept {
  lower_solve_impl(L, ld, n, inv_diag, x);
}
HMPC_AVX2_FMA void lower_transpose_solve_avx2(const double* L, int ld, int n,
                                              const double* inv_diag, double* x) noexcept {
  lower_transpose_solve_impl<true>(L, ld, n, inv_diag, x);
}
HMPC_AVX2_FMA void add_gram_lower_avx2(double* H, int ldh, const double* G, int ldg, int rows,
                                       int cols) noexcept {
  add_gram_lower_blocked(H, ldh, G, ldg, rows, cols);
}
}  // namespace
#define HMPC_DISPATCH(name, ...) \
  if (use_avx2()) return name##_avx2(__VA_ARGS__)
#else
#define HMPC_DISPATCH(name, ...)
#endif

bool cholesky_lower(double* a, int n, double* inv_diag) noexcept {
  HMPC_DISPATCH(cholesky, a, n, inv_diag);
  return cholesky_simple(a, n, inv_diag);
}

void lower_solve(const double* L, int ld, int n, const double* inv_diag, double* x) noexcept {
  HMPC_DISPATCH(lower_solve, L, ld, n, inv_diag, x);
  lower_solve_impl(L, ld, n, inv_diag, x);
}

void lower_transpose_solve(const double* L, int ld, int n, const double* inv_diag,
                           double* x) noexcept {
  HMPC_DISPATCH(lower_transpose_solve, L, ld, n, inv_diag, x);
  lower_transpose_solve_impl<false>(L, ld, n, inv_diag, x);
}

void add_gram_lower(double* H, int ldh, const double* G, int ldg, int rows, int cols) noexcept {
  HMPC_DISPATCH(add_gram_lower, H, ldh, G, ldg, rows, cols);
  add_gram_lower_impl(H, ldh, G, ldg, rows, cols);
}

}  // namespace hmpc
