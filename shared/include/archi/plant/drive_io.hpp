#pragma once
// The one interface between the control loop and the drives: the simulated plant is one
// implementation, a hardware backend (a DAQ board, an EtherCAT master) would be another.
// Every call is made from the real-time loop: implementations must not allocate, lock or
// block.
#include <cstdint>

#include "archi/model/pose.hpp"

namespace archi {

/// What the drives report at the start of a tick.
struct DriveReadout {
  DrivePositions position = DrivePositions::Zero();  ///< encoder positions q (m)
  bool ok = true;             ///< false: the backend lost the drives (cable, amplifier fault)
  std::uint32_t faults = 0;   ///< backend-specific fault bits, 0 when ok
};

class DriveIo {
 public:
  virtual ~DriveIo() = default;
  /// Sample the encoders. Real-time.
  virtual DriveReadout read() = 0;
  /// Command the amplifiers' force loops; held until the next write (one tick). Real-time.
  virtual void write(const DriveForces& forces) = 0;
  /// Power stage on or off; off, the drives produce no force whatever is written. Real-time.
  virtual void set_enabled(bool enabled) = 0;
  /// For status lines: "simulated plant", "comedi /dev/comedi0", ...
  virtual const char* name() const = 0;
};

}  // namespace archi
