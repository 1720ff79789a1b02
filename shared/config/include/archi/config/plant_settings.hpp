#pragma once
// The simulated machine's own parameters, beyond the Machine it shares with the controller:
// [plant] in the machine configuration.
#include <array>
#include <cstdint>

namespace archi {

struct PlantSettings {
  /// s: the amplifier's force loop, first order; its bandwidth is 1/(2π τ) (800 Hz).
  double amplifier_time_constant = 0.0002;
  double encoder_resolution = 1.0e-6;  ///< m per count
  int substeps = 10;                   ///< integration steps per control tick
  bool gravity = false;                ///< gravity along −y (the prototype moves in a
                                       ///< horizontal plane)
  /// Imperfections of the simulated robot that the controller does not know.
  std::array<double, 4> arm_length_error{0.0, 0.0, 0.0, 0.0};  ///< m, added to L_i
  std::array<double, 4> drive_offset{0.0, 0.0, 0.0, 0.0};      ///< m, encoder zero errors

  /// The compliant plant (docs/model.md "The compliant plant"): each arm an axial
  /// spring-damper between its carriage and its joint, each carriage its own body. 0: the
  /// rigid plant, and the damping must be 0 too.
  double arm_stiffness = 0.0;  ///< k, N/m, each arm
  double arm_damping = 0.0;    ///< b, N·s/m, each arm, in parallel with its spring
  /// Standard deviation of a Gaussian noise added to each encoder reading before it is
  /// counted, drawn anew every control tick from a seeded sequence (m; 0: none).
  double encoder_noise = 0.0;
  std::uint64_t encoder_noise_seed = 1;
  /// A cogging force of each drive, −A sin(2π c / p) at carriage position c, whatever the
  /// command: amplitude A (N; 0: none) and period p along the rail (m).
  double force_ripple = 0.0;
  double force_ripple_period = 0.032;
};

}  // namespace archi
