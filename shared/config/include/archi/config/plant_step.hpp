#pragma once
// How finely the simulated plant must integrate its arms' springs and dampers
// (docs/model.md "The compliant plant", "Integration").
#include <cmath>

#include "archi/config/plant_settings.hpp"
#include "archi/model/compliant_dynamics.hpp"
#include "archi/model/machine.hpp"

namespace archi {

/// Largest h·ω_max the RK4 step may take on the arms' highest mode: RK4 then loses
/// (hω)⁶/72 < 4·10⁻⁶ of that mode's energy per step and its phase error is below 10⁻⁴ rad.
inline constexpr double kMaxArmPhaseStep = 0.25;

/// The fewest integration steps per control tick (`period`, s) that keep h √(k S) within
/// kMaxArmPhaseStep and h b S within 1 (S = arm_mobility_bound): 1 for the rigid plant.
inline int required_substeps(const Machine& machine, const PlantSettings& plant, double period) {
  const double s = arm_mobility_bound(machine);
  const double stiff = period * std::sqrt(plant.arm_stiffness * s) / kMaxArmPhaseStep;
  const double damped = period * plant.arm_damping * s;
  return std::max(1, static_cast<int>(std::ceil(std::max(stiff, damped) - 1e-9)));
}

}  // namespace archi
