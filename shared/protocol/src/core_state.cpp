#include "archi/protocol/core_state.hpp"

namespace archi {

std::string_view state_name(CoreState s) {
  switch (s) {
    case CoreState::disabled:
      return "disabled";
    case CoreState::enabled:
      return "enabled";
    case CoreState::jogging:
      return "jogging";
    case CoreState::moving:
      return "moving";
    case CoreState::stopping:
      return "stopping";
    case CoreState::fault:
      return "fault";
  }
  return "unknown";
}

std::string_view fault_name(FaultCode f) {
  switch (f) {
    case FaultCode::none:
      return "none";
    case FaultCode::estop:
      return "e-stop";
    case FaultCode::console_lost:
      return "console lost";
    case FaultCode::following_error:
      return "following error";
    case FaultCode::drive_overspeed:
      return "drive overspeed";
    case FaultCode::drive_fault:
      return "drive fault";
    case FaultCode::pose_lost:
      return "pose lost";
    case FaultCode::workspace:
      return "workspace";
    case FaultCode::loop_stalled:
      return "loop stalled";
    case FaultCode::command_guard:
      return "drive command guard";
  }
  return "unknown";
}

std::string_view program_state_name(ProgramState p) {
  switch (p) {
    case ProgramState::empty:
      return "empty";
    case ProgramState::loading:
      return "loading";
    case ProgramState::ready:
      return "ready";
    case ProgramState::running:
      return "running";
    case ProgramState::paused:
      return "paused";
  }
  return "unknown";
}

std::string_view plant_kind_name(PlantKind k) {
  switch (k) {
    case PlantKind::simulated:
      return "simulated";
    case PlantKind::simulated_board:
      return "simulated board";
    case PlantKind::hardware:
      return "hardware";
  }
  return "hardware";
}

}  // namespace archi
