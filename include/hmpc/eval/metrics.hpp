#pragma once
/// \file metrics.hpp
/// Distribution statistics of per-step errors (paper section IV-A box plots).
#include <vector>

namespace hmpc {

/// Box-plot statistics of a sample. Quantiles by linear interpolation
/// between order statistics (numpy's default). Whiskers: the most extreme
/// samples within 1.5 IQR of the quartiles; outliers: samples beyond them.
struct Stats {
  double median = 0, p25 = 0, p75 = 0, p95 = 0, p99 = 0, p999 = 0, max = 0, rms = 0;
  double whisker_low = 0, whisker_high = 0;
  int outliers = 0;
  int count = 0;
};

/// Statistics of `values` (copied and sorted; empty -> all zero).
Stats compute_stats(std::vector<double> values);

/// Linear-interpolation quantile of a sorted sample, p in [0, 1].
double quantile_sorted(const std::vector<double>& sorted, double p);

}  // namespace hmpc
