#pragma once
// The machine states an operator sees, the faults that latch, and what the core drives.
#include <cstdint>
#include <optional>
#include <string_view>

namespace archi {

enum class CoreState : std::uint8_t {
  disabled = 0,  ///< drives off, no force
  enabled = 1,   ///< drives on, holding the current setpoint
  jogging = 2,   ///< following a jog velocity while its lease lasts
  moving = 3,    ///< running a move or a program
  stopping = 4,  ///< controlled stop in progress (e-stop, fault, console lost, program stop)
  fault = 5,     ///< a fault latched; drives off; only `reset` (at rest) leaves it
};
inline constexpr int kCoreStates = 6;

/// Why the core latched a fault. Only an explicit reset clears it.
enum class FaultCode : std::uint8_t {
  none = 0,
  estop = 1,            ///< an e-stop was asked for
  console_lost = 2,     ///< the commanding client's heartbeat stopped while moving or jogging
  following_error = 3,  ///< |x_d − x| above the configured limit
  drive_overspeed = 4,  ///< a measured drive speed above the drive speed limit
  drive_fault = 5,      ///< the drive backend reported a fault or lost the drives
  pose_lost = 6,        ///< the forward model found no pose for the encoder readings
  workspace = 7,        ///< the measured pose left the workspace (a stroke, the arms' reach)
  loop_stalled = 8,     ///< a tick came later than the stall limit while the drives were on
  command_guard = 9,    ///< the force to write was not finite: zero written, drives cut
};
inline constexpr int kFaultCodes = 10;

/// The machining program held by the core.
enum class ProgramState : std::uint8_t {
  empty = 0,    ///< nothing loaded
  loading = 1,  ///< between program_begin and program_commit
  ready = 2,    ///< committed and checked, can start
  running = 3,
  paused = 4,  ///< decelerated to rest along the path (feed 0), can resume
};

/// What the core drives, set from how it was started (archi-rtcore --plant) and published in
/// its status: the operator must never take a simulation for the machine, nor the machine for a
/// simulation. 0 is hardware, where a mistake costs most: a status that does not say, or says
/// something this build does not know, is taken for hardware.
enum class PlantKind : std::uint8_t {
  hardware = 0,         ///< the machine's drives (--plant comedi)
  simulated = 1,        ///< the simulated plant (--plant sim): nothing moves
  simulated_board = 2,  ///< the Comedi backend against the simulated board (--plant comedi-sim)
};

std::string_view state_name(CoreState s);  ///< "disabled", "enabled", ...
std::string_view fault_name(FaultCode f);  ///< "none", "e-stop", "console lost", ...
std::string_view program_state_name(ProgramState p);
/// "simulated", "simulated board", "hardware" (also for a value this build does not know).
std::string_view plant_kind_name(PlantKind k);

}  // namespace archi
