// The loop's histogram percentiles against the sorted samples themselves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "loop_statistics.hpp"

namespace archi {
namespace {

/// The p-quantile by rank ⌊p·n⌋ (at least 1) of the sorted samples, as the upper edge of its
/// 1 µs bin (at most 1001 µs: the overflow bin) and never above the maximum.
double reference(std::vector<std::int64_t> ns, double p) {
  std::sort(ns.begin(), ns.end());
  const auto rank =
      std::max<std::size_t>(1, static_cast<std::size_t>(p * static_cast<double>(ns.size())));
  const double bin_edge = std::min<double>(static_cast<double>(ns[rank - 1] / 1000 + 1), 1001.0);
  return std::min(bin_edge, static_cast<double>(ns.back()) / 1000.0);
}

TEST(LatencyHistogram, PercentilesMatchTheSortedSamples) {
  std::mt19937 rng(7);
  std::lognormal_distribution<double> latency(std::log(30'000.0), 1.2);  // ns, a long tail
  std::vector<std::int64_t> ns;
  LatencyHistogram h;
  for (int i = 0; i < 100000; ++i) {
    const auto v = static_cast<std::int64_t>(latency(rng));
    ns.push_back(v);
    h.add(v);
  }
  const LatencySummary s = h.summary();
  EXPECT_EQ(s.p50_us, reference(ns, 0.5));
  EXPECT_EQ(s.p99_us, reference(ns, 0.99));
  EXPECT_EQ(s.p999_us, reference(ns, 0.999));
  EXPECT_DOUBLE_EQ(s.max_us, static_cast<double>(*std::max_element(ns.begin(), ns.end())) / 1000.0);
  double sum = 0.0;
  for (auto v : ns) sum += static_cast<double>(v);
  EXPECT_NEAR(s.mean_us, sum / static_cast<double>(ns.size()) / 1000.0, 1e-6);
  EXPECT_GT(h.overflow(), 0u);  // the tail reaches past 1 ms: the overflow bin is exercised
}

TEST(LoopStatistics, CountsOverrunsAndAveragesThePeriod) {
  LoopStatistics stats;
  stats.add(10'000, 20'000, 0, false);  // the first tick has no period
  stats.add(12'000, 20'000, 500'000, false);
  stats.add(600'000, 20'000, 1'100'000, true);
  const LoopSummary s = stats.summary();
  EXPECT_EQ(s.ticks, 3u);
  EXPECT_EQ(s.overruns, 1u);
  EXPECT_DOUBLE_EQ(s.period_mean_us, 800.0);
  EXPECT_NE(stats.to_json(true, "x").find("\"overruns\": 1"), std::string::npos);
}

}  // namespace
}  // namespace archi
