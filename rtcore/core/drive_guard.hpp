#pragma once
// The last check before the amplifiers: whatever the controller computed, what is written is
// finite and within the drive force limit. The controller already saturates; this guard is
// what holds if it ever does not.
#include <cmath>

#include "archi/model/pose.hpp"

namespace archi {

struct GuardedForces {
  DriveForces forces = DriveForces::Zero();  ///< what may be written
  bool finite = true;    ///< false: a NaN or infinity was computed; `forces` is zero
  bool clamped = false;  ///< some force was beyond the limit and was clamped to it
};

/// Real-time.
inline GuardedForces guard_drive_forces(const DriveForces& computed, double limit) noexcept {
  GuardedForces g;
  if (!computed.allFinite()) {
    g.finite = false;
    return g;
  }
  g.forces = computed.cwiseMax(-limit).cwiseMin(limit);
  g.clamped = (g.forces.array() != computed.array()).any();
  return g;
}

}  // namespace archi
