#pragma once
// Making the calling thread a real-time one: locked memory, a pre-faulted stack, SCHED_FIFO,
// optionally pinned to one CPU. What was refused is reported, not thrown: the core then runs
// at normal priority and says so loudly.
#include <string>

namespace archi {

struct RealtimeRequest {
  bool enabled = true;  ///< false: --no-realtime, skip it all
  int priority = 80;    ///< SCHED_FIFO priority, 1..99
  int cpu = -1;         ///< pin to this CPU, −1 for none
};

struct RealtimeSetup {
  bool memory_locked = false;
  bool fifo = false;
  bool pinned = false;
  std::string description;  ///< "SCHED_FIFO 80, memory locked, cpu 1" or what was refused
  bool realtime() const { return memory_locked && fifo; }
};

/// Applies `request` to the calling thread (mlockall for the whole process). Call before the
/// loop starts and after the other threads are created (they keep the normal policy).
RealtimeSetup enter_realtime(const RealtimeRequest& request);

}  // namespace archi
