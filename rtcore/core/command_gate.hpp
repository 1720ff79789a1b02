#pragma once
// Whether a command may take effect (docs/design.md "Real-time core"): its record (checksum, the
// holder's protocol version, its fields: check_fields), then the machine's state as the core
// has it (a latched fault, homing, the state, a pending plan check, the program). Judged
// whole before anything changes: the gate changes nothing, the core acts on what it admits.
#include <cstdint>

#include "archi/config/machine_config.hpp"
#include "archi/model/pose.hpp"
#include "archi/protocol/command.hpp"
#include "archi/protocol/core_state.hpp"
#include "core_settings.hpp"
#include "fixed_text.hpp"
#include "plan_exchange.hpp"

namespace archi {

/// The machine as a command is judged against it: the core's state at the command's turn.
struct MachineView {
  CoreState state = CoreState::disabled;
  FaultCode fault = FaultCode::none;
  bool shutting_down = false;
  std::uint32_t client_version = kProtocolVersion;  ///< what the holder announced
  bool homed = true;
  bool homing = false;  ///< a homing sequence runs
  bool plan_pending = false;
  bool at_rest = true;  ///< the nacelle's filtered speeds are below the rest thresholds
  // The drives as read this tick.
  bool drives_ok = true;
  std::uint32_t drive_faults = 0;
  std::uint8_t home_wired = 0;
  std::uint8_t home_active = 0;
  bool pose_valid = true;
  Pose measured = Pose::Zero();
  Pose hold = Pose::Zero();  ///< where the machine holds (enabled)
  MotionContext context;     ///< now
  // The program.
  ProgramState program = ProgramState::empty;
  int program_count = 0;    ///< segments received since program_begin
  int program_checked = 0;  ///< of these, checked
  bool program_more = false;
  double program_motion = 0.0;  ///< s in the batch being loaded
  /// Slots a segment may take: those before the oldest segment still kept (ProgramQueue).
  int program_free_slots = static_cast<int>(kProgramCapacity);
  Pose program_start = Pose::Zero();
  MotionContext program_context;  ///< what the committed program was checked in
};

/// What the gate says of a command.
struct Admission {
  enum class Verdict : std::uint8_t {
    refused,     ///< answered refused, for `reason`, with `text`
    answered,    ///< answered accepted with `text`; nothing to do ("drives already off")
    proceed,     ///< to take effect now
    check_plan,  ///< to take effect once its plan check passed
  };
  Verdict verdict = Verdict::proceed;
  RejectReason reason = RejectReason::none;
  MessageText text;
};

class CommandGate {
 public:
  /// `config` and `settings` are kept by reference: they outlive the gate.
  CommandGate(const MachineConfig& config, const CoreSettings& settings)
      : config_(config), settings_(settings) {}

  /// Whether `c` may take effect on `machine`, and if not, why. A move and a program commit
  /// take effect after their plan check; so does a strategy change during a move or a
  /// program. Real-time.
  [[nodiscard]] Admission admit(const Command& c, const MachineView& machine) const;

 private:
  void admit_enable(const MachineView& m, Admission& a) const;
  void admit_jog(const Command& c, const MachineView& m, Admission& a) const;
  void admit_program(const Command& c, const MachineView& m, Admission& a) const;
  void admit_home(const MachineView& m, Admission& a) const;

  const MachineConfig& config_;
  const CoreSettings& settings_;
};

}  // namespace archi
