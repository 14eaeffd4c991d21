#include <gtest/gtest.h>

#include <cmath>

#include "hmpc/eval/metrics.hpp"

using namespace hmpc;

TEST(Metrics, QuantilesWhiskersAndOutliersOfAKnownSample) {
  // 1..9 and one far outlier: numpy.percentile gives p25 = 3.25, p75 = 7.75.
  std::vector<double> v = {9, 1, 2, 3, 4, 5, 6, 7, 8, 100};
  const Stats s = compute_stats(v);
  EXPECT_EQ(s.count, 10);
  EXPECT_DOUBLE_EQ(s.median, 5.5);
  EXPECT_DOUBLE_EQ(s.p25, 3.25);
  EXPECT_DOUBLE_EQ(s.p75, 7.75);
  EXPECT_DOUBLE_EQ(s.max, 100);
  EXPECT_EQ(s.outliers, 1);  // fence 7.75 + 1.5 * 4.5 = 14.5
  EXPECT_DOUBLE_EQ(s.whisker_high, 9);
  EXPECT_DOUBLE_EQ(s.whisker_low, 1);
  double ss = 0;
  for (double x : v) ss += x * x;
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(ss / 10));
}

TEST(Metrics, EmptySampleIsAllZero) {
  const Stats s = compute_stats({});
  EXPECT_EQ(s.count, 0);
  EXPECT_EQ(s.max, 0);
}
