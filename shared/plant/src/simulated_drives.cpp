#include "archi/plant/simulated_drives.hpp"

namespace archi {

SimulatedDrives::SimulatedDrives(const MachineConfig& config, const Pose& start)
    : plant_(config, start), period_(config.control.period) {}

DriveReadout SimulatedDrives::read() {
  DriveReadout out;
  out.position = plant_.encoder_positions();
  out.faults = plant_.faults();
  out.ok = out.faults == 0;
  return out;
}

void SimulatedDrives::write(const DriveForces& forces) {
  plant_.command(forces);
  plant_.advance(period_);
}

}  // namespace archi
