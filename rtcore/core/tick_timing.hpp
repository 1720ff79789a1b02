#pragma once
// When one tick of the core's loop woke and how: what the loop runner hands each tick.
#include <cstdint>

namespace archi {

/// When one tick woke and how (CLOCK_MONOTONIC, ns).
struct TickTiming {
  std::int64_t wake_ns = 0;          ///< when the tick started
  std::int64_t wake_latency_ns = 0;  ///< wake_ns minus the grid instant it was due at
  std::int64_t period_ns = 0;        ///< since the previous tick's wake-up, 0 on the first
  bool overrun = false;              ///< grid instants were missed before this one
};

}  // namespace archi
