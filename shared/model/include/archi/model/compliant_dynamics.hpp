#pragma once
// Dynamics of the compliant ARCHI (docs/model.md "The compliant plant"). Each carriage is its
// own body, mass m_d at c_i on its rail; its arm is an axial spring-damper of rest length L_i,
// stiffness k and damping b from the carriage's point P_i = (c_i, 0) to the arm's joint B_i(x)
// (B12 for drives 1, 2, B34 for drives 3, 4), massless as in the rigid model:
//
//   r_i = B_i − P_i,   ℓ_i = |r_i|,   e_i = r_i / ℓ_i,   ε_i = ℓ_i − L_i
//   ε̇_i = e_iᵀ (J_B,i ẋ − (ċ_i, 0)),   T_i = k ε_i + b ε̇_i        (arm tension)
//
//   M_n ẍ   = −Σ_i J_B,iᵀ e_i T_i + G
//   m_d c̈_i = F_i + cogging_i − friction(ċ_i) + e_i,x T_i
//
// with J_B,i = ∂B_i/∂x (2×3) and M_n, G as in dynamics.hpp. The mass matrix is constant; the
// rigid model is the limit k → ∞, where ε → 0 makes c_i = q_i(x). Real-time safe.
#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"

namespace archi {

/// The arms' axial spring-damper, the same for the four arms.
struct ArmSpring {
  double stiffness = 0.0;  ///< k (N/m)
  double damping = 0.0;    ///< b (N·s/m)
};

/// Position and velocity of the nacelle and of the four carriages.
struct CompliantState {
  Pose x = Pose::Zero();
  PoseRate xd = PoseRate::Zero();
  DrivePositions c = DrivePositions::Zero();  ///< carriage positions on their rails (m)
  DriveVelocities cd = DriveVelocities::Zero();
};

/// What the arms do at a state.
struct ArmForces {
  Wrench nacelle = Wrench::Zero();                    ///< −Σ J_B,iᵀ e_i T_i
  DriveForces carriage = DriveForces::Zero();         ///< e_i,x T_i, along the rails (N)
  DriveVector elongation = DriveVector::Zero();       ///< ε_i (m), > 0 stretched
  DriveVector elongation_rate = DriveVector::Zero();  ///< ε̇_i (m/s)
  DriveVector tension = DriveVector::Zero();          ///< T_i (N)
};

/// The arms' forces at `s` on geometry `g` (its arm lengths are the rest lengths; its encoder
/// offsets play no part).
ArmForces arm_forces(const Geometry& g, const ArmSpring& spring, const CompliantState& s);

/// The arms' elastic energy Σ ½ k ε_i² (J).
double spring_energy(const Geometry& g, double stiffness, const Pose& x, const DrivePositions& c);

/// ½ ẋᵀ M_n ẋ + ½ m_d Σ ċ_i² (J).
double kinetic_energy(const Inertia& inertia, const PoseRate& xd, const DriveVelocities& cd);

/// S = 4 (1/m_n + d²/I_n + 1/m_d) (1/kg): an upper bound, at any pose and carriage
/// positions, on λ_max(G M⁻¹ Gᵀ) with G = ∂ε/∂(x, c), M = diag(M_n, m_d I). Each row of G has
/// |e_i| = 1 and |∂B/∂θ| = d, so λ_max ≤ trace(G M⁻¹ Gᵀ) ≤ S. The arms' highest natural
/// frequency is then at most √(k S) (rad/s) and their dampers' fastest decay rate b S (1/s).
inline double arm_mobility_bound(const Machine& machine) {
  const Inertia& in = machine.inertia;
  const double d = machine.geometry.half_width;
  return kDrives * (1.0 / in.nacelle_mass + d * d / in.nacelle_inertia + 1.0 / in.drive_mass);
}

}  // namespace archi
