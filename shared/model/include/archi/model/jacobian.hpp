#pragma once
// Velocity and statics of ARCHI (paper eq. 1, 5):
//
//   q̇ = J_m ẋ,            row i = [1, −σ_i y_b/s_i, ∂x_b/∂θ − σ_i (y_b/s_i) ∂y_b/∂θ]
//   F_nac = J_mᵀ F_d,     F_d = J_mᵀ⁺ F_nac + λ·k,  k spanning Ker(J_mᵀ)
//
// with σ = (−1, +1, −1, +1), b = B12 for drives 1, 2 and B34 for drives 3, 4.
// On equal arms this is the paper's matrix:
//   [1,  y12/s1, d( sinθ − y12/s1·cosθ)]
//   [1, −y12/s1, d( sinθ + y12/s1·cosθ)]
//   [1,  y34/s2, d(−sinθ + y34/s2·cosθ)]
//   [1, −y34/s2, d(−sinθ − y34/s2·cosθ)]
#include <optional>

#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"

namespace archi {

/// J_m at a pose; nothing where an arm cannot reach it. Real-time safe.
std::optional<Jacobian> jacobian(const Geometry& g, const Pose& x);

/// dJ_m/dt along ẋ, for q̈ = J_m ẍ + J̇_m ẋ. Real-time safe.
std::optional<Jacobian> jacobian_derivative(const Geometry& g, const Pose& x, const PoseRate& xd);

/// Unit vector k with J_mᵀ k = 0, by cofactors (k_i = (−1)^i det of J_m without row i),
/// so that it varies smoothly with the pose and never flips sign on its own. Its sum is
/// zero (first row of J_mᵀ). Where J_m is rank-deficient or not finite (the norm of the
/// cofactors at most kSingularNullVectorNorm) there is no such k: the zero vector, and
/// `*singular` (if given) is set true; otherwise false. Real-time safe.
DriveVector null_vector(const Jacobian& jm, bool* singular = nullptr);
inline constexpr double kSingularNullVectorNorm = 1e-12;

/// ẋ = J_m⁺ q̇ (paper eq. 2), least squares. Real-time safe.
PoseRate pose_rate(const Jacobian& jm, const DriveVelocities& qd);

}  // namespace archi
