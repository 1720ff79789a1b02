#pragma once
// How long each side waits for the other's heartbeat before it considers it gone, and for a
// plan check.
#include <chrono>

namespace archi {

/// The core is considered lost when its heartbeat is older than this (or its pid is gone).
inline constexpr std::chrono::milliseconds kCoreTimeout{150};
/// The core stops a motion when the commanding client's heartbeat is older than this.
inline constexpr std::chrono::milliseconds kConsoleTimeout{200};
/// The core's planner gives up on a plan check that runs longer than this (3600 s of motion,
/// the most a program may hold, take about 25 s) and refuses its command.
inline constexpr std::chrono::seconds kPlanCheckTimeLimit{60};

}  // namespace archi
