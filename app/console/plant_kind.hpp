#pragma once
// What the core drives, which the operator must never mistake: the simulated plant, the
// Comedi backend against a simulated board, or hardware. Read from the plant's name in the
// status (DriveIo::name(): "simulated plant", "simulated Comedi board", "Comedi
// /dev/comedi0"); a name the console does not know is taken for hardware, where a mistake
// costs most.
#include <string_view>

namespace archi::console {

enum class PlantKind { simulated, simulated_board, hardware };

inline PlantKind plant_kind(std::string_view plant_name) {
  if (plant_name == "simulated plant") return PlantKind::simulated;
  if (plant_name == "simulated Comedi board") return PlantKind::simulated_board;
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
