#pragma once
// The clock of the core: ticks on an absolute grid (clock_nanosleep, CLOCK_MONOTONIC,
// TIMER_ABSTIME), and the non-real-time service thread beside it (plan checks, log output).
#include <atomic>
#include <cstdint>
#include <thread>

#include "core.hpp"
#include "log_ring.hpp"
#include "planner.hpp"

namespace archi {

/// Runs `core` every `period_ns` until `stop` is set or `duration_s` (> 0) has passed. A tick
/// that wakes a whole period late or more is an overrun: the missed grid instants are skipped,
/// not caught up. Real-time: call it from the thread enter_realtime() prepared.
void run_loop(Core& core, std::int64_t period_ns, const std::atomic<bool>& stop, double duration_s);

/// Serves plan checks and writes the loop's log lines to stderr, every 200 µs, at normal
/// priority. Started before the loop thread turns real-time, so it keeps SCHED_OTHER.
class ServiceThread {
 public:
  ServiceThread(Planner& planner, LogRing& log);
  ~ServiceThread();  ///< stops and joins; drains the log one last time
  ServiceThread(const ServiceThread&) = delete;
  ServiceThread& operator=(const ServiceThread&) = delete;

 private:
  Planner& planner_;
  LogRing& log_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace archi
