#pragma once
// The immutable description of one ARCHI machine: geometry, inertias, limits.
// Defaults are those of docs/model.md (the paper's prototype plus stated assumptions);
// a machine configuration file overrides them (config/machine_config.hpp).
#include <array>

namespace archi {

/// Where the arms are. Per-arm lengths and encoder offsets let a simulated machine be
/// imperfect while the controller keeps the nominal one (paper II.2.1).
struct Geometry {
  std::array<double, 4> arm_length{0.88, 0.88, 0.88, 0.88};  ///< L_i (m)
  double half_width = 0.055;                                 ///< d: half the nacelle width (m)
  /// Encoder zero error o_i (m): drive i reads q_i = true position − o_i.
  std::array<double, 4> drive_offset{0.0, 0.0, 0.0, 0.0};
};

struct Stroke {
  double min = 0.0;  ///< m
  double max = 0.0;  ///< m
};

/// What the machine must never leave, whatever it is told.
struct Limits {
  double drive_force = 750.0;  ///< N, each drive
  double drive_speed = 2.5;    ///< m/s, each drive
  std::array<Stroke, 4> stroke{Stroke{0.0, 0.9}, Stroke{1.2, 2.1}, Stroke{0.0, 0.9},
                               Stroke{1.2, 2.1}};
  /// Arm angle to the rails must stay in [min, max]: near 0 the arms are flat and give no
  /// y force; near 90° they are vertical and the two drives of a sub-robot meet.
  double min_arm_angle = 0.2617993877991494;  ///< rad (15°)
  double max_arm_angle = 1.3089969389957472;  ///< rad (75°)
  double drive_body_length = 0.25;            ///< m: closest two drives of one sub-robot may be
};

/// Moving masses and friction (docs/model.md "Masses and friction": total moving mass ≈ 15 kg).
struct Inertia {
  double drive_mass = 3.15;       ///< kg, each drive carriage
  double nacelle_mass = 2.4;      ///< kg, nacelle with its arms, centre of mass at C
  double nacelle_inertia = 0.01;  ///< kg·m², about C
  double coulomb_friction = 4.0;  ///< N, each drive
  double viscous_friction = 3.0;  ///< N·s/m, each drive
};

struct Machine {
  Geometry geometry;
  Inertia inertia;
  Limits limits;
};

}  // namespace archi
