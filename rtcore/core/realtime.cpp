#include "realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <system_error>

namespace archi {

namespace {

/// Touches this much stack now, so that the loop never page-faults on it.
constexpr std::size_t kPrefaultStack = 256 * 1024;

[[gnu::noinline]] void prefault_stack() {
  unsigned char stack[kPrefaultStack];
  std::memset(stack, 0, sizeof stack);
  asm volatile("" : : "r"(stack) : "memory");  // keep the writes: they are the point
}

std::string error_text(int err) { return std::generic_category().message(err); }

}  // namespace

RealtimeSetup enter_realtime(const RealtimeRequest& request) {
  RealtimeSetup setup;
  if (!request.enabled) {
    setup.description = "not real-time: --no-realtime";
    return setup;
  }
  std::string refused;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    setup.memory_locked = true;
  } else {
    refused += "mlockall refused (" + error_text(errno) + ")";
  }
  prefault_stack();

  sched_param param{};
  param.sched_priority = request.priority;
  if (const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); err == 0) {
    setup.fifo = true;
  } else {
    refused += std::string(refused.empty() ? "" : "; ") + "SCHED_FIFO " +
               std::to_string(request.priority) + " refused (" + error_text(err) + ")";
  }

  if (request.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(request.cpu), &set);
    if (const int err = pthread_setaffinity_np(pthread_self(), sizeof set, &set); err == 0) {
      setup.pinned = true;
    } else {
      refused += std::string(refused.empty() ? "" : "; ") + "pinning to cpu " +
                 std::to_string(request.cpu) + " refused (" + error_text(err) + ")";
    }
  }

  if (setup.realtime()) {
    setup.description = "SCHED_FIFO " + std::to_string(request.priority) + ", memory locked";
    if (setup.pinned) setup.description += ", cpu " + std::to_string(request.cpu);
    if (!refused.empty()) setup.description += " (" + refused + ")";
  } else {
    setup.description = "not real-time: " + refused;
  }
  return setup;
}

}  // namespace archi
