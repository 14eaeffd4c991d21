// The control loop's dense kernels (src/math/dense_kernels.hpp) against
// Eigen's: the Cholesky factor against Eigen's LLT, the triangular solves
// against their residuals and Eigen's solves, the Gram update against the
// dense product, at sizes on and off the kernels' four-wide blocking, with
// leading dimensions larger than the block (the solver's trailing blocks).
// Every test runs on both builds of the kernels, the baseline and, where
// the CPU has it, the AVX2+FMA one (skipped elsewhere).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "hmpc/common.hpp"
#include "hmpc/math/dense_kernels.hpp"

using namespace hmpc;

namespace {
const int kSizes[] = {1, 2, 3, 4, 5, 7, 8, 9, 13, 60, 61, 70};

Matrix random_spd(int n, std::mt19937& rng) {
  std::normal_distribution<double> d(0.0, 1.0);
  Matrix B(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B(i, j) = d(rng);
  return B * B.transpose() + 0.1 * Matrix::Identity(n, n);
}

Vector random_vector(int n, std::mt19937& rng) {
  std::normal_distribution<double> d(0.0, 1.0);
  Vector v(n);
  for (int i = 0; i < n; ++i) v[i] = d(rng);
  return v;
}

class DenseKernels : public ::testing::TestWithParam<KernelIsa> {
 protected:
  void SetUp() override {
    if (GetParam() == KernelIsa::Avx2Fma && supported_kernel_isa() != KernelIsa::Avx2Fma)
      GTEST_SKIP() << "this CPU has no AVX2 + FMA";
    set_kernel_isa(GetParam());
    ASSERT_EQ(active_kernel_isa(), GetParam());
  }
  void TearDown() override { set_kernel_isa(KernelIsa::Avx2Fma); }
};
}  // namespace

INSTANTIATE_TEST_SUITE_P(Isa, DenseKernels,
                         ::testing::Values(KernelIsa::Baseline, KernelIsa::Avx2Fma),
                         [](const auto& param_info) {
                           return param_info.param == KernelIsa::Baseline ? "baseline" : "avx2_fma";
                         });

TEST_P(DenseKernels, CholeskyIsEigensFactorAndReadsNoUpperTriangle) {
  std::mt19937 rng(1);
  for (int n : kSizes) {
    const Matrix H = random_spd(n, rng);
    Matrix a = H;
    a.triangularView<Eigen::StrictlyUpper>().setConstant(  // never read
        std::numeric_limits<double>::quiet_NaN());
    Vector inv(n);
    ASSERT_TRUE(cholesky_lower(a.data(), n, inv.data())) << n;
    const Matrix L_eigen = H.llt().matrixL();
    const Matrix L = a.triangularView<Eigen::Lower>();
    EXPECT_LT((L - L_eigen).norm(), 1e-12 * L_eigen.norm()) << n;
    EXPECT_LT((L * L.transpose() - H).norm(), 1e-12 * H.norm()) << n;
    for (int j = 0; j < n; ++j) EXPECT_DOUBLE_EQ(inv[j], 1.0 / a(j, j)) << n;
    // Outside the 4 x 4 diagonal blocks the upper triangle is not written.
    for (int j = 1; j < n; ++j)
      for (int i = 0; i < j; ++i)
        if (i / 4 != j / 4) {
          ASSERT_TRUE(std::isnan(a(i, j))) << n << ": " << i << ", " << j;
        }
  }
}

TEST_P(DenseKernels, CholeskyRefusesANonPositiveOrNanPivot) {
  std::mt19937 rng(2);
  for (int n : {1, 5, 60}) {
    Matrix a = random_spd(n, rng);
    a(n - 1, n - 1) = -1e6;  // the last pivot turns negative
    Vector inv(n);
    EXPECT_FALSE(cholesky_lower(a.data(), n, inv.data())) << n;
    Matrix b = random_spd(n, rng);
    b(n / 2, n / 2) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(cholesky_lower(b.data(), n, inv.data())) << n;
  }
}

TEST_P(DenseKernels, TriangularSolvesOnTrailingBlocksMatchEigens) {
  std::mt19937 rng(3);
  for (int n : kSizes) {
    Matrix a = random_spd(n, rng);
    const Matrix H = a;
    Vector inv(n);
    ASSERT_TRUE(cholesky_lower(a.data(), n, inv.data()));
    // Every trailing block (f .. n-1), leading dimension n, as the solver's
    // make_row() uses them.
    for (int f = 0; f < n; f += std::max(1, n / 7)) {
      const int len = n - f;
      const Matrix L = a.bottomRightCorner(len, len).triangularView<Eigen::Lower>();
      const Vector b = random_vector(len, rng);
      Vector x = b;
      lower_solve(a.data() + f * n + f, n, len, inv.data() + f, x.data());
      const Vector x_eigen = L.triangularView<Eigen::Lower>().solve(b);
      EXPECT_LT((L * x - b).norm(), 1e-12 * (1.0 + b.norm()) * L.norm()) << n << " " << f;
      EXPECT_LT((x - x_eigen).norm(), 1e-10 * (1.0 + x_eigen.norm())) << n << " " << f;
      Vector y = b;
      lower_transpose_solve(a.data() + f * n + f, n, len, inv.data() + f, y.data());
      const Vector y_eigen = L.transpose().triangularView<Eigen::Upper>().solve(b);
      EXPECT_LT((L.transpose() * y - b).norm(), 1e-12 * (1.0 + b.norm()) * L.norm())
          << n << " " << f;
      EXPECT_LT((y - y_eigen).norm(), 1e-10 * (1.0 + y_eigen.norm())) << n << " " << f;
    }
    // Both solves together: H^{-1} b.
    const Vector b = random_vector(n, rng);
    Vector x = b;
    lower_solve(a.data(), n, n, inv.data(), x.data());
    lower_transpose_solve(a.data(), n, n, inv.data(), x.data());
    EXPECT_LT((H * x - b).norm(), 1e-9 * (1.0 + b.norm())) << n;
  }
}

TEST_P(DenseKernels, GramUpdateAddsGtGToTheLowerTriangleAndNothingOutsideTheDiagonalBlocks) {
  std::mt19937 rng(4);
  for (int rows : {1, 2, 3, 4, 5, 6, 7, 12, 13})
    for (int cols : {1, 3, 4, 6, 17, 60}) {
      const int ldg = cols + 5, ldh = cols + 3;
      // Past `cols` G is NaN: a kernel that read it would spoil H.
      RowMatrix G = RowMatrix::Constant(rows, ldg, std::numeric_limits<double>::quiet_NaN());
      for (int r = 0; r < rows; ++r) G.row(r).head(cols) = random_vector(cols, rng).transpose();
      Matrix H0 = random_spd(ldh, rng);
      Matrix H = H0;
      add_gram_lower(H.data(), ldh, G.data(), ldg, rows, cols);
      const Matrix GtG = G.leftCols(cols).transpose() * G.leftCols(cols);
      for (int c2 = 0; c2 < ldh; ++c2)
        for (int c1 = 0; c1 < ldh; ++c1) {
          const bool in_block = c1 < cols && c2 < cols;
          const double without = H0(c1, c2);
          const double with = in_block ? without + GtG(c1, c2) : without;
          const double tol = 1e-12 * (1.0 + std::abs(with));
          if (in_block && c1 >= c2) {
            ASSERT_NEAR(H(c1, c2), with, tol)
                << rows << " x " << cols << " at " << c1 << ", " << c2;
          } else if (in_block && c1 / 4 == c2 / 4) {  // upper, in a diagonal 4 x 4 block
            ASSERT_TRUE(std::abs(H(c1, c2) - with) <= tol || H(c1, c2) == without)
                << rows << " x " << cols << " at " << c1 << ", " << c2;
          } else {
            ASSERT_EQ(H(c1, c2), without) << rows << " x " << cols << " at " << c1 << ", " << c2;
          }
        }
    }
}
