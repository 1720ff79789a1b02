#pragma once
// Waiting for the machine to come to rest, as several archi-ctl commands do.
#include "archi/protocol/client.hpp"

namespace archi::ctl {

/// Moving, jogging or in a controlled stop.
bool in_motion(CoreState s);

/// Until the machine is no longer moving, jogging or stopping, heartbeating meanwhile; then
/// prints where it rests. kRefused on a fault or after `timeout_s`; throws CoreLost.
int wait_for_rest(CoreClient& core, double timeout_s);

}  // namespace archi::ctl
