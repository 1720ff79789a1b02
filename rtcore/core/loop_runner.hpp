#pragma once
// The clock of the core: ticks on an absolute grid (clock_nanosleep, CLOCK_MONOTONIC,
// TIMER_ABSTIME), and the non-real-time service thread beside it (plan checks, log output).
#include <atomic>
#include <cstdint>
#include <thread>

#include "core.hpp"
#include "log_ring.hpp"
#include "planner.hpp"
#include "work_offset_store.hpp"

namespace archi {

/// Stop signals received (SIGTERM, SIGINT), counted by the signal handler.
using StopSignals = std::atomic<int>;
static_assert(StopSignals::is_always_lock_free);

/// Runs `core` every `period_ns` until it is told to stop, then stops the machine as a stop
/// category 1 (SS1) does: the first stop signal, or the end of `duration_s` (> 0), starts a
/// controlled stop along the path (Core::begin_shutdown) and the loop ends once the machine
/// is at rest with the drives off (at most the core's stop timeout later); a second signal
/// during that stop ends the loop at once, and the caller's Core::shutdown() cuts the drives.
/// A tick that wakes a whole period late or more is an overrun: the missed grid instants are
/// skipped, not caught up. Real-time: call it from the thread enter_realtime() prepared.
/// Returns true for a controlled stop, false when a second signal cut it short.
bool run_loop(Core& core, std::int64_t period_ns, const StopSignals& signals, double duration_s);

/// Serves plan checks and writes the loop's log lines to stderr, each on its own thread at
/// normal priority (so that a long plan check never holds the log back), every 200 µs; the log
/// thread also writes changed work offsets to `offsets`' state file (none: not kept). Started
/// before the loop thread turns real-time, so both keep SCHED_OTHER.
class ServiceThread {
 public:
  ServiceThread(Planner& planner, LogRing& log, WorkOffsetStore* offsets = nullptr);
  ~ServiceThread();  ///< stops and joins; drains the log and saves the offsets one last time
  ServiceThread(const ServiceThread&) = delete;
  ServiceThread& operator=(const ServiceThread&) = delete;

 private:
  Planner& planner_;
  LogRing& log_;
  WorkOffsetStore* offsets_;
  std::atomic<bool> stop_{false};
  std::thread planner_thread_;
  std::thread log_thread_;
};

}  // namespace archi
