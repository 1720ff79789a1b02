#pragma once
// The core's clock: the ticks counted, and core time, which starts at the first tick's wake-up
// (CLOCK_MONOTONIC) so that stops, leases and the status's uptime read in seconds since the
// loop began. Real-time: no allocation, no lock.
#include <cstdint>

namespace archi {

class CoreClock {
 public:
  /// A tick woke at `wake_ns` (CLOCK_MONOTONIC, ns): the first one starts core time. Real-time.
  void wake(std::int64_t wake_ns);
  /// The tick's work is done: the next one counts. Real-time.
  void tick_done() { ++tick_; }

  std::uint64_t tick() const { return tick_; }  ///< this tick's number; ticks done before it
  bool first_tick() const { return tick_ == 0; }
  std::int64_t now_ns() const { return now_ns_; }  ///< this tick's wake-up, CLOCK_MONOTONIC
  double now() const { return now_; }              ///< s since the first tick's wake-up

 private:
  std::uint64_t tick_ = 0;
  std::int64_t start_ns_ = 0;
  std::int64_t now_ns_ = 0;
  double now_ = 0.0;
};

}  // namespace archi
