#pragma once
// The real-time loop's log: lines go into a lock-free ring and a non-real-time thread writes
// them to stderr. A full ring drops the line and counts it; the loop never waits.
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string_view>

#include "archi/protocol/spsc_ring.hpp"
#include "archi/protocol/wire.hpp"

namespace archi {

struct LogLine {
  std::int64_t time_ns = 0;  ///< CLOCK_MONOTONIC when posted
  char text[kTextCapacity] = {};
};

class LogRing {
 public:
  /// Real-time.
  void post(std::string_view text, std::int64_t time_ns) noexcept {
    LogLine line;
    line.time_ns = time_ns;
    copy_text(line.text, text);
    if (!ring_.push(line)) dropped_.fetch_add(1, std::memory_order_relaxed);
  }

  /// Not real-time: writes the queued lines to `out`, prefixed with `prefix`.
  void drain(std::FILE* out, const char* prefix) {
    while (auto line = ring_.pop()) std::fprintf(out, "%s%s\n", prefix, line->text);
    const std::uint64_t lost = dropped_.exchange(0, std::memory_order_relaxed);
    if (lost > 0)
      std::fprintf(out, "%s(%llu log lines dropped)\n", prefix,
                   static_cast<unsigned long long>(lost));
    std::fflush(out);
  }

 private:
  SpscRing<LogLine, 256> ring_;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace archi
