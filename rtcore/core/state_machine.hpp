#pragma once
// The core's states and its controlled stops (docs/design.md "Stops and faults"): the state an
// operator sees, the fault latched and its text, the stop under way (why, since when), whether
// the drives are on and whether the core is shutting down. This decides the transitions: which
// fault a new one replaces, where a stop ends (holding, or drives off with or without a fault),
// what a stop must do to the motion under way. Core moves the machine (the drives, the setpoint
// source, the plan check, the homing) as each transition says. Real-time: no allocation, no lock.
#include <cstdint>
#include <string_view>

#include "archi/protocol/core_state.hpp"
#include "archi/protocol/status.hpp"
#include "fixed_text.hpp"

namespace archi {

/// Why a controlled stop runs. All but program_stop end with the drives off; estop,
/// console_lost and loop_stalled latch their fault.
enum class StopReason : std::uint8_t {
  none,
  estop,
  console_lost,
  loop_stalled,
  program_stop,
  shutdown,
  degraded  ///< a drive failed: on the three others, then drives off (drive_fault latched)
};

class StateMachine {
 public:
  /// What a stop asks of the motion under way.
  enum class Interrupt : std::uint8_t {
    nothing,  ///< no motion: holding, disabled, faulted or already stopping
    jog,      ///< the jog decelerates to rest
    motion,   ///< the move or program ramps its feed to 0 along its path, at the full rate
  };

  /// Drives on, holding.
  void enable();
  /// Drives off, no fault.
  void disable();
  /// A jog (or the homing's search) starts: jogging.
  void jog_started() { state_ = CoreState::jogging; }
  /// A move or a program starts: moving.
  void motion_started() { state_ = CoreState::moving; }
  /// The jog came to rest or the motion ended: holding.
  void motion_ended() { state_ = CoreState::enabled; }
  /// The fault is cleared, drives off; `t` gets the line ("fault cleared (e-stop); ...").
  void reset(MessageText& t);

  /// A controlled stop for `reason` at core time `now` (s); `fault` (with `text`) latches
  /// unless a fault already is. A stop during a program stop takes over its reason (it ends
  /// with the drives off); a stop with the drives off only latches. Real-time.
  Interrupt begin_stop(StopReason reason, FaultCode fault, std::string_view text, double now);
  /// The stop is over: a program stop ends holding (true), any other with the drives off, in
  /// fault if one is latched (false). Real-time.
  bool finish_stop();
  /// A hard fault cuts the drives now: it replaces a latched stop's fault (e-stop, console
  /// lost, loop stalled, a degraded stop's), not another hard one. Real-time.
  void latch(FaultCode fault, std::string_view text);
  /// The fault's text says something new (the degraded stop's end).
  void retell_fault(std::string_view text) { copy_text(fault_text_, text); }
  /// The stop started more than `timeout` s before core time `now`.
  bool stop_overdue(double now, double timeout) const { return now - stop_started_ > timeout; }

  /// The stop before exit begins; false if it already had.
  bool begin_shutdown();
  /// Drives off after the last tick; a latched fault stays.
  void shut_down();
  /// The shutdown's stop is over: drives off, no stop under way.
  bool shutdown_complete() const {
    return shutting_down_ && state_ != CoreState::stopping && !drives_enabled_;
  }

  CoreState state() const { return state_; }
  FaultCode fault() const { return fault_; }
  std::string_view fault_text() const { return text_of(fault_text_); }
  StopReason stop_reason() const { return stop_reason_; }
  double stop_started() const { return stop_started_; }  ///< s, core time
  bool drives_enabled() const { return drives_enabled_; }
  bool shutting_down() const { return shutting_down_; }

  /// The status's state, fault, its text and drives-on fields.
  void fill_status(StatusSnapshot& st) const;

 private:
  CoreState state_ = CoreState::disabled;
  FaultCode fault_ = FaultCode::none;
  char fault_text_[kTextCapacity] = {};
  StopReason stop_reason_ = StopReason::none;
  double stop_started_ = 0.0;  ///< s, core time
  bool drives_enabled_ = false;
  bool shutting_down_ = false;
};

}  // namespace archi
