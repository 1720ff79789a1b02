#pragma once
// archi-ctl move --fastest: a straight move as fast as the drives allow under the strategy the
// core runs (time_optimal_feed.hpp), within every drive's speed and force limit and leaving room
// for any feed change (pause, stop ramp). Planned here from the core's setpoint, then loaded as a
// chain of segments that the core plan-checks like any program, and run at 100 % feed.
#include "archi/config/machine_config.hpp"
#include "archi/model/pose.hpp"
#include "archi/protocol/client.hpp"

namespace archi::ctl {

/// Exit status: 0 at the target (or started, without `wait`), kRefused when the planner or the
/// core refuses it (the reason printed) or the motion faults; throws CoreLost.
int fastest_move(CoreClient& core, const Pose& target, const MachineConfig& config, bool wait);

}  // namespace archi::ctl
