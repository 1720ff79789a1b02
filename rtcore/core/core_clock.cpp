#include "core_clock.hpp"

namespace archi {

void CoreClock::wake(std::int64_t wake_ns) {
  if (tick_ == 0) start_ns_ = wake_ns;
  now_ns_ = wake_ns;
  now_ = static_cast<double>(wake_ns - start_ns_) * 1e-9;
}

}  // namespace archi
