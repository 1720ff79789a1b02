#pragma once
// Rigid-body dynamics of ARCHI by virtual work (docs/model.md "Dynamics"): massless
// arms, the nacelle (mass m_n, inertia I_n about its centre C) and four drive carriages of mass
// m_d moving along x. With q̇ = J_m ẋ and q̈ = J_m ẍ + J̇_m ẋ, each carriage passes
// F_d − friction(q̇) − m_d q̈ through its arm, and the nacelle's own inertia takes the rest:
//
//   (M_n + m_d J_mᵀ J_m) ẍ + m_d J_mᵀ J̇_m ẋ = J_mᵀ (F_d − friction(q̇)) + G,
//
// M_n = diag(m_n, m_n, I_n), G = [0, −m_n g, 0] when gravity acts along −y (the rails then
// carry the carriages' weight). Every function is real-time safe.
#include <Eigen/Core>
#include <optional>

#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"

namespace archi {

inline constexpr double kStandardGravity = 9.80665;  ///< m/s²

/// Speed below which the Coulomb friction is smoothed: tanh(q̇ / this). A true sign() would
/// make the rigid model stiff and non-integrable at rest. m/s.
inline constexpr double kFrictionSmoothingSpeed = 0.001;

/// M(x) = M_n + m_d J_mᵀ J_m (kg, kg, kg·m²); nothing where an arm cannot reach the pose.
std::optional<Eigen::Matrix3d> mass_matrix(const Machine& machine, const Pose& x);

/// m_d J_mᵀ J̇_m ẋ: the carriages' velocity-dependent inertial forces seen at the nacelle.
std::optional<Wrench> bias_wrench(const Machine& machine, const Pose& x, const PoseRate& xd);

/// The wrench F_nac = J_mᵀ (F_d − friction) the drives must apply at the nacelle for the
/// acceleration `xdd`: M ẍ + m_d J_mᵀ J̇_m ẋ − G. `gravity` (m/s² along −y, 0 for the
/// horizontal machine). Friction is per drive: add friction(q̇) to the distributed forces.
std::optional<Wrench> inverse_dynamics(const Machine& machine, const Pose& x, const PoseRate& xd,
                                       const PoseRate& xdd, double gravity = 0.0);

/// ẍ under the drive forces `forces`, friction included: the model solved for ẍ.
std::optional<PoseRate> forward_dynamics(const Machine& machine, const Pose& x, const PoseRate& xd,
                                         const DriveForces& forces, double gravity = 0.0);

/// The same from J_m and J̇_m already computed at (x, ẋ) (the plant's integrator needs them).
PoseRate forward_dynamics(const Inertia& inertia, const Jacobian& jm, const Jacobian& jm_rate,
                          const PoseRate& xd, const DriveForces& forces, double gravity = 0.0);

/// Friction force of one drive moving at `qd`, opposing the motion (N):
/// F_c tanh(q̇ / kFrictionSmoothingSpeed) + b q̇.
double friction(const Inertia& inertia, double qd);

/// The same for the four drives.
DriveForces friction(const Inertia& inertia, const DriveVelocities& qd);

/// Kinetic energy ½ ẋᵀ M ẋ (J).
std::optional<double> kinetic_energy(const Machine& machine, const Pose& x, const PoseRate& xd);

}  // namespace archi
