#include "loop_runner.hpp"

#include <time.h>

#include <cstdint>
#include <limits>

namespace archi {

namespace {

constexpr timespec kServicePause{0, 200'000};  ///< between two looks of the service threads

timespec to_timespec(std::int64_t ns) {
  return timespec{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

}  // namespace

bool run_loop(Core& core, std::int64_t period_ns, const StopSignals& signals, double duration_s) {
  std::int64_t next = (monotonic_ns() / period_ns + 2) * period_ns;  // on the grid, a little ahead
  const std::int64_t end = duration_s > 0.0 ? next + static_cast<std::int64_t>(duration_s * 1e9)
                                            : std::numeric_limits<std::int64_t>::max();
  std::int64_t previous_wake = 0;
  for (;;) {
    const timespec at = to_timespec(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) != 0) {
    }  // EINTR: a signal (the stop request is checked after the tick)
    TickTiming timing;
    timing.wake_ns = monotonic_ns();
    timing.wake_latency_ns = timing.wake_ns - next;
    timing.period_ns = previous_wake > 0 ? timing.wake_ns - previous_wake : 0;
    timing.overrun = timing.wake_latency_ns >= period_ns;
    core.tick(timing);
    previous_wake = timing.wake_ns;
    next += period_ns;
    if (timing.overrun) next += (timing.wake_latency_ns / period_ns) * period_ns;

    const int received = signals.load(std::memory_order_relaxed);
    if (received >= 2) return false;
    if (!core.shutting_down() && (received >= 1 || next >= end)) {
      core.begin_shutdown(received >= 1 ? "stop signal" : "end of --duration");
    }
    if (core.shutdown_complete()) return true;
  }
}

ServiceThread::ServiceThread(Planner& planner, LogRing& log, WorkOffsetStore* offsets)
    : planner_(planner), log_(log), offsets_(offsets) {
  planner_thread_ = std::thread([this] {
    while (!stop_.load(std::memory_order_acquire)) {
      while (planner_.serve_once()) {
      }
      nanosleep(&kServicePause, nullptr);
    }
  });
  log_thread_ = std::thread([this] {
    constexpr const char* kPrefix = "archi-rtcore: ";
    while (!stop_.load(std::memory_order_acquire)) {
      log_.drain(stderr, kPrefix);
      if (offsets_) offsets_->save_pending(stderr, kPrefix);
      nanosleep(&kServicePause, nullptr);
    }
    log_.drain(stderr, kPrefix);
    if (offsets_) offsets_->save_pending(stderr, kPrefix);
  });
}

ServiceThread::~ServiceThread() {
  stop_.store(true, std::memory_order_release);
  planner_thread_.join();
  log_thread_.join();
}

}  // namespace archi
