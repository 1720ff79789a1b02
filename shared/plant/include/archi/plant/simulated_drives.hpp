#pragma once
// The drive I/O of the simulated machine: the Plant behind the DriveIo interface, so that the
// real-time core runs the same loop against it as against hardware.
#include "archi/config/machine_config.hpp"
#include "archi/plant/drive_io.hpp"
#include "archi/plant/plant.hpp"

namespace archi {

class SimulatedDrives : public DriveIo {
 public:
  /// The plant of `config` at rest at `start`. Throws std::invalid_argument if it cannot be
  /// there.
  SimulatedDrives(const MachineConfig& config, const Pose& start);

  /// The quantised encoders; not ok, with the PlantFault bits, while a drive is beyond its
  /// stroke (a limit switch) or once the plant has failed. Real-time.
  DriveReadout read() override;
  /// Commands the amplifiers and advances the plant by one control period with the command
  /// held (zero-order hold; the amplifier lag inside). Real-time.
  void write(const DriveForces& forces) override;
  void set_enabled(bool enabled) override { plant_.set_enabled(enabled); }
  const char* name() const override { return "simulated plant"; }

  const Plant& plant() const { return plant_; }

 private:
  Plant plant_;
  double period_;
};

}  // namespace archi
