#pragma once
// The simulated machine's own parameters, beyond the Machine it shares with the controller:
// [plant] in the machine configuration.
#include <array>

namespace archi {

struct PlantSettings {
  double amplifier_time_constant = 0.0002;  ///< s: the amplifier's force loop, first order
  double encoder_resolution = 1.0e-6;       ///< m per count
  int substeps = 10;                        ///< integration steps per control tick
  bool gravity = false;                     ///< gravity along −y (the prototype moves in a
                                            ///< horizontal plane)
  /// Imperfections of the simulated robot that the controller does not know.
  std::array<double, 4> arm_length_error{0.0, 0.0, 0.0, 0.0};  ///< m, added to L_i
  std::array<double, 4> drive_offset{0.0, 0.0, 0.0, 0.0};      ///< m, encoder zero errors
};

}  // namespace archi
