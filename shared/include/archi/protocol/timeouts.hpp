#pragma once
// How long each side waits for the other's heartbeat before it considers it gone.
#include <chrono>

namespace archi {

/// The core is considered lost when its heartbeat is older than this (or its pid is gone).
inline constexpr std::chrono::milliseconds kCoreTimeout{150};
/// The core stops a motion when the commanding client's heartbeat is older than this.
inline constexpr std::chrono::milliseconds kConsoleTimeout{200};

}  // namespace archi
