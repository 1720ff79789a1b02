#include "state_machine.hpp"

#include <cstring>

namespace archi {

void StateMachine::enable() {
  drives_enabled_ = true;
  state_ = CoreState::enabled;
}

void StateMachine::disable() {
  drives_enabled_ = false;
  state_ = CoreState::disabled;
}

void StateMachine::reset(MessageText& t) {
  t << "fault cleared (" << fault_name(fault_) << "); drives off: enable to continue";
  fault_ = FaultCode::none;
  fault_text_[0] = '\0';
  state_ = CoreState::disabled;
}

StateMachine::Interrupt StateMachine::begin_stop(StopReason reason, FaultCode fault,
                                                 std::string_view text, double now) {
  const bool latching = fault != FaultCode::none;
  if (latching && fault_ == FaultCode::none) {
    fault_ = fault;
    copy_text(fault_text_, text);
  }
  Interrupt interrupt = Interrupt::nothing;
  switch (state_) {
    case CoreState::disabled:
    case CoreState::fault:
      if (latching) state_ = CoreState::fault;
      return Interrupt::nothing;
    case CoreState::stopping:
      // A fault or a shutdown during a program stop still ends with the drives off.
      if (reason != StopReason::program_stop && stop_reason_ == StopReason::program_stop)
        stop_reason_ = reason;
      return Interrupt::nothing;
    case CoreState::enabled:
      break;
    case CoreState::jogging:
      interrupt = Interrupt::jog;
      break;
    case CoreState::moving:
      interrupt = Interrupt::motion;
      break;
  }
  state_ = CoreState::stopping;
  stop_reason_ = reason;
  stop_started_ = now;
  return interrupt;
}

bool StateMachine::finish_stop() {
  const bool holding = stop_reason_ == StopReason::program_stop;
  if (holding) {
    state_ = CoreState::enabled;
  } else {
    drives_enabled_ = false;
    state_ = fault_ == FaultCode::none ? CoreState::disabled : CoreState::fault;
  }
  stop_reason_ = StopReason::none;
  return holding;
}

void StateMachine::latch(FaultCode fault, std::string_view text) {
  if (fault_ == FaultCode::none || fault_ == FaultCode::estop ||
      fault_ == FaultCode::console_lost || fault_ == FaultCode::loop_stalled ||
      stop_reason_ == StopReason::degraded) {
    // A hard fault during a controlled stop replaces the stop's reason: it is what cut the drives.
    fault_ = fault;
    copy_text(fault_text_, text);
  }
  drives_enabled_ = false;
  state_ = CoreState::fault;
  stop_reason_ = StopReason::none;
}

bool StateMachine::begin_shutdown() {
  if (shutting_down_) return false;
  shutting_down_ = true;
  return true;
}

void StateMachine::shut_down() {
  drives_enabled_ = false;
  if (state_ != CoreState::fault) state_ = CoreState::disabled;
}

void StateMachine::fill_status(StatusSnapshot& st) const {
  st.state = state_;
  st.fault = fault_;
  st.drives_enabled = drives_enabled_;
  std::memcpy(st.fault_text, fault_ == FaultCode::none ? "" : fault_text_,
              fault_ == FaultCode::none ? 1 : sizeof st.fault_text);
}

}  // namespace archi
