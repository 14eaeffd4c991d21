#include "hmpc/eval/metrics.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace hmpc {

double quantile_sorted(const std::vector<double>& s, double p) {
  assert(!s.empty() && p >= 0 && p <= 1);
  const double pos = p * static_cast<double>(s.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, s.size() - 1);
  return s[lo] + (pos - static_cast<double>(lo)) * (s[hi] - s[lo]);
}

Stats compute_stats(std::vector<double> v) {
  Stats st;
  if (v.empty()) return st;
  std::sort(v.begin(), v.end());
  st.count = static_cast<int>(v.size());
  st.median = quantile_sorted(v, 0.5);
  st.p25 = quantile_sorted(v, 0.25);
  st.p75 = quantile_sorted(v, 0.75);
  st.p95 = quantile_sorted(v, 0.95);
  st.p99 = quantile_sorted(v, 0.99);
  st.p999 = quantile_sorted(v, 0.999);
  st.max = v.back();
  double ss = 0;
  for (double x : v) ss += x * x;
  st.rms = std::sqrt(ss / static_cast<double>(v.size()));
  const double iqr = st.p75 - st.p25;
  const double lo_fence = st.p25 - 1.5 * iqr, hi_fence = st.p75 + 1.5 * iqr;
  st.whisker_low = st.p25;
  st.whisker_high = st.p75;
  for (double x : v) {
    if (x < lo_fence || x > hi_fence) {
      ++st.outliers;
      continue;
    }
    st.whisker_low = std::min(st.whisker_low, x);
    st.whisker_high = std::max(st.whisker_high, x);
  }
  return st;
}

}  // namespace hmpc
