#pragma once
// What the core drives, which the operator must never mistake: the simulated plant, the
// Comedi backend against a simulated board, or hardware. The core says which in its status
// (StatusSnapshot::plant_kind, from how it was started); the plant's name is only shown.
#include "archi/protocol/status.hpp"

namespace archi::console {

/// What the core says it drives; a kind this build does not know is taken for hardware.
inline PlantKind plant_kind(const StatusSnapshot& s) {
  switch (s.plant_kind) {
    case PlantKind::simulated:
    case PlantKind::simulated_board:
      return s.plant_kind;
    case PlantKind::hardware:
      break;
  }
  return PlantKind::hardware;
}

/// The state bar's badge: "SIMULATED", "SIMULATED BOARD", "HARDWARE".
inline const char* plant_badge_text(PlantKind kind) {
  switch (kind) {
    case PlantKind::simulated:
      return "SIMULATED";
    case PlantKind::simulated_board:
      return "SIMULATED BOARD";
    case PlantKind::hardware:
      return "HARDWARE";
  }
  return "HARDWARE";
}

}  // namespace archi::console
