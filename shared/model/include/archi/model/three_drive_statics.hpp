#pragma once
// Statics and velocity of ARCHI on three drives, when one has failed (docs/model.md "Three
// drives"). Without drive f the machine is no longer redundant: J_3, J_m without row f, is
// square, and its statics are unique,
//
//   J_3ᵀ (F_3 − friction_3) = F_nac + J_fᵀ friction_f,   F_f = 0,
//
// the failed carriage still moving with the nacelle and its friction carried by the others.
// J_3 is singular exactly where the null vector's component k_f is zero (k_f is ± det J_3 over
// the norm of the four cofactors), and |k_f| bounds what the three drives cost against the
// four. With k a unit vector, F̄ = J_mᵀ⁺ F_nac the minimum Euclidean forces (no friction) and
// F_3 = F̄ − (F̄_f / k_f) k the three-drive ones, F̄ ⊥ k gives
//
//   ‖F_3‖ ≤ ‖F̄‖ / |k_f|,
//
// and the pose rate from three encoders, J_3⁻¹ q̇_3, is J_m⁺ of a q̇ whose norm is at most
// ‖q̇_3‖ / |k_f|: |k_f| ∈ [0, 1] is the sub-robot's conditioning, 1/|k_f| the most the loss of
// drive f multiplies the drive forces and the encoder noise in the pose by. Every function is
// real-time safe.
#include <optional>

#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"

namespace archi {

/// |k_f| of the unit null vector of `jm`: 0 where the three drives other than `failed`
/// (0..3) are singular (or J_m has no null vector), up to 1. Real-time safe.
double three_drive_conditioning(const Jacobian& jm, int failed);

/// The drive forces (N) with drive `failed` (0..3) at zero and the three others producing
/// `wrench` at the nacelle, every carriage's `friction` included (the failed one's too, as it
/// is dragged along): J_mᵀ (F − friction) = wrench with F_failed = 0. Nothing where those
/// three drives are singular (conditioning below 1e-9) or the input is not finite.
std::optional<DriveForces> three_drive_forces(const Jacobian& jm, int failed, const Wrench& wrench,
                                              const DriveForces& friction);

/// ẋ = J_3⁻¹ q̇_3 from the three drives other than `failed`; the failed drive's velocity plays no
/// part. Nothing where those three are singular.
std::optional<PoseRate> three_drive_pose_rate(const Jacobian& jm, int failed,
                                              const DriveVelocities& qd);

}  // namespace archi
