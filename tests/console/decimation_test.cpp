// The console's history ring and its min/max decimation, against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "min_max_decimation.hpp"
#include "sample_ring.hpp"

namespace archi::console {
namespace {

PlotSample at(double t, double value) {
  PlotSample s;
  s.time_s = t;
  s.force_N = {value, -value, 2 * value, 0.0};
  s.error_x_mm = value;
  return s;
}

TEST(SampleRing, KeepsTheNewestSamplesInOrderAcrossTheWrap) {
  SampleRing ring(1000);
  std::vector<double> times;
  for (int i = 0; i < 2500; ++i) {
    ring.append(at(i * 0.001, std::sin(i * 0.01)));
    times.push_back(i * 0.001);
  }
  ASSERT_EQ(ring.size(), 1000u);
  EXPECT_EQ(ring.total_appended(), 2500u);
  for (std::size_t i = 0; i < ring.size(); ++i) {
    EXPECT_DOUBLE_EQ(ring.time(i), times[1500 + i]);
    EXPECT_DOUBLE_EQ(ring.value(Channel::force2, i),
                     -std::sin((1500.0 + static_cast<double>(i)) * 0.01));
  }
  for (double t : {1.4, 1.5, 1.5005, 1.9999, 2.499, 2.6}) {
    const auto ref =
        std::lower_bound(times.begin() + 1500, times.end(), t) - (times.begin() + 1500);
    EXPECT_EQ(ring.lower_bound(t), static_cast<std::size_t>(ref)) << t;
  }
}

TEST(SampleRing, ANewCoreWhoseTimeStartsOverClearsTheHistory) {
  SampleRing ring(100);
  for (int i = 0; i < 50; ++i) ring.append(at(10.0 + i * 0.1, 1.0));
  ring.append(at(0.5, 2.0));
  EXPECT_EQ(ring.size(), 1u);
  EXPECT_DOUBLE_EQ(ring.value(Channel::error_x_mm, 0), 2.0);
  EXPECT_EQ(ring.total_appended(), 51u);
}

struct ColumnTruth {
  double min = INFINITY, max = -INFINITY;
  int count = 0;
};

TEST(Decimation, KeepsEveryColumnsExtremesAndOnlyRealSamples) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(0.1, 0.9), noise(-1.0, 1.0);
  const double dt = 0.0005;
  const int n = 130000;
  SampleRing ring(n);
  std::map<double, double> truth;  // time -> value of every sample
  for (int i = 0; i < n; ++i) {
    const double t = (i + jitter(rng)) * dt;
    const double v = 100.0 * std::sin(t * 3.0) + 20.0 * noise(rng) + (i % 9973 == 0 ? 500.0 : 0.0);
    ring.append(at(t, v));
    truth[t] = v;
  }
  const double t0 = 3.21, t1 = 63.21;
  const int columns = 997;
  DecimatedCurve out;
  decimate_min_max(ring, Channel::error_x_mm, t0, t1, columns, out);

  ASSERT_FALSE(out.empty());
  EXPECT_LE(out.t.size(), 4u * (columns + 2));
  EXPECT_LT(out.t.size(), static_cast<std::size_t>(n) / 20);  // it did reduce
  for (std::size_t i = 0; i < out.t.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(out.t[i], out.t[i - 1]);
    }
    const auto it = truth.find(out.t[i]);
    ASSERT_NE(it, truth.end()) << "a decimated point that is no sample";
    EXPECT_EQ(it->second, out.v[i]);
  }
  // Brute force per column, and over the window.
  std::vector<ColumnTruth> brute(columns), kept(columns);
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& [t, v] : truth) {
    if (t < t0 || t >= t1) continue;
    const int c = static_cast<int>(std::floor((t - t0) / (t1 - t0) * columns));
    brute[c].min = std::min(brute[c].min, v);
    brute[c].max = std::max(brute[c].max, v);
    ++brute[c].count;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  for (std::size_t i = 0; i < out.t.size(); ++i) {
    if (out.t[i] < t0 || out.t[i] >= t1) continue;
    const int c = static_cast<int>(std::floor((out.t[i] - t0) / (t1 - t0) * columns));
    kept[c].min = std::min(kept[c].min, out.v[i]);
    kept[c].max = std::max(kept[c].max, out.v[i]);
    ++kept[c].count;
  }
  for (int c = 0; c < columns; ++c) {
    ASSERT_GT(brute[c].count, 0);
    EXPECT_EQ(kept[c].min, brute[c].min) << "column " << c;
    EXPECT_EQ(kept[c].max, brute[c].max) << "column " << c;
    EXPECT_LE(kept[c].count, 4);
  }
  EXPECT_EQ(out.min, lo);
  EXPECT_EQ(out.max, hi);
  // The line reaches both edges of the window.
  EXPECT_LT(out.t.front(), t0);
  EXPECT_GT(out.t.back(), t1);
}

TEST(Decimation, FewerSamplesThanColumnsPassThroughUnchanged) {
  SampleRing ring(100);
  for (int i = 0; i < 50; ++i) ring.append(at(i * 0.1, i * i));
  DecimatedCurve out;
  decimate_min_max(ring, Channel::force1, -1.0, 10.0, 800, out);
  ASSERT_EQ(out.t.size(), 50u);
  for (int i = 0; i < 50; ++i) {
    EXPECT_DOUBLE_EQ(out.t[i], i * 0.1);
    EXPECT_DOUBLE_EQ(out.v[i], i * i);
  }
}

TEST(Decimation, AnEmptyWindowGivesNothing) {
  SampleRing ring(10);
  DecimatedCurve out;
  decimate_min_max(ring, Channel::force1, 0.0, 1.0, 100, out);
  EXPECT_TRUE(out.empty());
  ring.append(at(0.5, 1.0));
  decimate_min_max(ring, Channel::force1, 1.0, 1.0, 100, out);  // no width
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace archi::console
