#include "loop_statistics.hpp"

#include <algorithm>
#include <sstream>

namespace archi {

void LatencyHistogram::add(std::int64_t ns) noexcept {
  const std::int64_t clamped = std::max<std::int64_t>(ns, 0);
  const std::int64_t bin = std::min<std::int64_t>(clamped / 1000, kBins);
  ++bins_[static_cast<std::size_t>(bin)];
  ++count_;
  max_ns_ = std::max(max_ns_, clamped);
  sum_ns_ += static_cast<double>(clamped);
}

LatencySummary LatencyHistogram::summary() const noexcept {
  LatencySummary s;
  if (count_ == 0) return s;
  s.max_us = static_cast<double>(max_ns_) / 1000.0;
  s.mean_us = sum_ns_ / static_cast<double>(count_) / 1000.0;
  // The smallest bin whose cumulative count reaches rank ⌈p·n⌉; its upper edge, but never
  // above the exact maximum.
  const double n = static_cast<double>(count_);
  const std::uint64_t r50 = static_cast<std::uint64_t>(std::max(1.0, 0.5 * n));
  const std::uint64_t r99 = static_cast<std::uint64_t>(std::max(1.0, 0.99 * n));
  const std::uint64_t r999 = static_cast<std::uint64_t>(std::max(1.0, 0.999 * n));
  std::uint64_t cumulative = 0;
  double* targets[] = {&s.p50_us, &s.p99_us, &s.p999_us};
  const std::uint64_t ranks[] = {r50, r99, r999};
  int next = 0;
  for (int bin = 0; bin <= kBins && next < 3; ++bin) {
    cumulative += bins_[static_cast<std::size_t>(bin)];
    while (next < 3 && cumulative >= ranks[next]) {
      *targets[next] = std::min(static_cast<double>(bin + 1), s.max_us);
      ++next;
    }
  }
  return s;
}

void LoopStatistics::add(std::int64_t wake_latency_ns, std::int64_t compute_ns,
                         std::int64_t period_ns, bool overrun) noexcept {
  wake_.add(wake_latency_ns);
  compute_.add(compute_ns);
  if (overrun) ++overruns_;
  if (period_ns > 0) {
    ++periods_;
    period_sum_ns_ += static_cast<double>(period_ns);
  }
}

LoopSummary LoopStatistics::summary() const noexcept {
  LoopSummary s;
  s.ticks = wake_.count();
  s.overruns = overruns_;
  s.wake_latency = wake_.summary();
  s.compute = compute_.summary();
  s.period_mean_us = periods_ > 0 ? period_sum_ns_ / static_cast<double>(periods_) / 1000.0 : 0.0;
  return s;
}

namespace {

void write_summary(std::ostringstream& o, const LatencySummary& s) {
  o << "{\"p50_us\": " << s.p50_us << ", \"p99_us\": " << s.p99_us << ", \"p999_us\": " << s.p999_us
    << ", \"max_us\": " << s.max_us << ", \"mean_us\": " << s.mean_us << "}";
}

void write_bins(std::ostringstream& o, const LatencyHistogram& h) {
  // [[bin lower edge in µs, count], ...] for the non-empty bins; the last bin is "≥ 1000 µs".
  o << "[";
  bool first = true;
  for (std::size_t i = 0; i < h.bins().size(); ++i) {
    if (h.bins()[i] == 0) continue;
    o << (first ? "" : ", ") << "[" << i << ", " << h.bins()[i] << "]";
    first = false;
  }
  o << "]";
}

std::string escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::string LoopStatistics::to_json(bool realtime, const std::string& realtime_text) const {
  const LoopSummary s = summary();
  std::ostringstream o;
  o << "{\n  \"ticks\": " << s.ticks << ",\n  \"overruns\": " << s.overruns
    << ",\n  \"realtime\": " << (realtime ? "true" : "false") << ",\n  \"realtime_text\": \""
    << escaped(realtime_text) << "\",\n  \"period_mean_us\": " << s.period_mean_us
    << ",\n  \"wake_latency\": ";
  write_summary(o, s.wake_latency);
  o << ",\n  \"compute\": ";
  write_summary(o, s.compute);
  o << ",\n  \"wake_latency_histogram_us\": ";
  write_bins(o, wake_);
  o << ",\n  \"compute_histogram_us\": ";
  write_bins(o, compute_);
  o << "\n}\n";
  return o.str();
}

}  // namespace archi
