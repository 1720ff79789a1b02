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
  bool ok = true;            ///< false: the backend lost the drives (cable, amplifier fault)
  std::uint32_t faults = 0;  ///< backend-specific fault bits, 0 when ok
  /// Bit i: drive i has failed on its own, and nothing else is wrong: its amplifier is in fault
  /// (it makes no force) or its encoder is lost (its position cannot be trusted; also in
  /// `encoder_lost`). The other drives still work, so the core may stop on them (the degraded
  /// stop, docs/design.md). 0 whenever a fault is not one drive's own (a limit switch, the
  /// e-stop chain, a failed read), even if a drive has failed too.
  std::uint8_t failed_drives = 0;
  std::uint8_t encoder_lost = 0;  ///< bit i: drive i's position cannot be trusted
  /// The external e-stop chain (or a drive's safe torque off) is open: power is removed by
  /// the safety circuit, whatever this program does. The core latches an e-stop at once.
  bool estop = false;
  /// Homing references, bit i for drive i: which drives have one (`*_wired`) and which are
  /// active now. A home switch is active on its −x side; an index pulse at its marker. A
  /// backend with absolute encoders, or a drive that homes itself (CiA 402 homing mode),
  /// reports none wired and positions that need no homing.
  std::uint8_t home_wired = 0;
  std::uint8_t home_active = 0;
  std::uint8_t index_wired = 0;
  std::uint8_t index_active = 0;
  /// The drives' other inputs, bit i for drive i, as wired and as read now, for the
  /// operator's lamps (their faults are in `faults` and `failed_drives` already). A backend
  /// without such inputs reports none wired.
  std::uint8_t amplifier_fault_wired = 0;
  std::uint8_t amplifier_fault = 0;
  std::uint8_t limit_wired = 0;
  std::uint8_t limit_active = 0;
  std::uint8_t encoder_fault_wired = 0;
  bool estop_wired = false;  ///< an e-stop chain input exists (`estop` is then read from it)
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
  /// The spindle output (M3 / M5), applied at the next write. A backend without one ignores
  /// it; the core records the spindle in its status and telemetry either way. Real-time.
  virtual void set_spindle(bool /*on*/) {}
  /// For status lines: "simulated plant", "comedi /dev/comedi0", ...
  virtual const char* name() const = 0;
};

}  // namespace archi
