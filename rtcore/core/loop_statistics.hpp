#pragma once
// How well the loop keeps its 500 µs grid: each tick's wake-up latency and compute time in
// 1 µs-bin histograms (to 1 ms, then one overflow bin), the exact maximum, and overruns.
#include <array>
#include <cstdint>
#include <string>

#include "archi/protocol/status.hpp"

namespace archi {

class LatencyHistogram {
 public:
  static constexpr int kBins = 1000;  ///< 1 µs each; one more for everything at or past 1 ms

  /// Real-time.
  void add(std::int64_t ns) noexcept;
  /// Percentiles (upper edge of the bin reaching the rank), max and mean. Real-time: one
  /// pass over the bins.
  LatencySummary summary() const noexcept;
  std::uint64_t count() const noexcept { return count_; }
  std::uint64_t overflow() const noexcept { return bins_[kBins]; }
  const std::array<std::uint64_t, kBins + 1>& bins() const { return bins_; }

 private:
  std::array<std::uint64_t, kBins + 1> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
  double sum_ns_ = 0.0;
};

class LoopStatistics {
 public:
  /// One tick: how late it woke, how long it worked, the wake-to-wake period (ns), and
  /// whether it overran (woke past its deadline). Real-time.
  void add(std::int64_t wake_latency_ns, std::int64_t compute_ns, std::int64_t period_ns,
           bool overrun) noexcept;
  /// Real-time.
  LoopSummary summary() const noexcept;
  const LatencyHistogram& wake_latency() const { return wake_; }
  const LatencyHistogram& compute() const { return compute_; }

  /// The summary and both histograms (non-empty bins) as JSON, for --stats-json. Not real-time.
  std::string to_json(bool realtime, const std::string& realtime_text) const;

 private:
  LatencyHistogram wake_;
  LatencyHistogram compute_;
  std::uint64_t overruns_ = 0;
  std::uint64_t periods_ = 0;
  double period_sum_ns_ = 0.0;
};

}  // namespace archi
