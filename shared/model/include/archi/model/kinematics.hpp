#pragma once
// Position models of ARCHI (paper II.2.1, docs/model.md "Geometry").
//
//   u = (cos θ, sin θ),  B12 = C − d·u,  B34 = C + d·u
//   q_i = x_b + σ_i √(L_i² − y_b²) − o_i,   σ = (−1, +1, −1, +1)
//
// with b = B12 for drives 1, 2 and B34 for drives 3, 4, and o_i the encoder offset. On the
// nominal machine (equal arms, no offsets): q1 = x12 − s1, q2 = x12 + s1, q3 = x34 − s2,
// q4 = x34 + s2 with the paper's s1 = √(L² − y12²), s2 = √(L² − y34²).
#include <optional>

#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"

namespace archi {

/// σ_i: the side of its joint drive i sits on, −1 for drives 1 and 3, +1 for drives 2 and 4.
inline constexpr double kDriveSide[kDrives] = {-1.0, +1.0, -1.0, +1.0};

/// The two arm joints of the nacelle.
struct ArmJoints {
  Eigen::Vector2d b12;  ///< B12, where arms 1 and 2 meet (sub-robot A)
  Eigen::Vector2d b34;  ///< B34, where arms 3 and 4 meet (sub-robot B)
  /// The joint drive i's arm ends at (i = 0..3): B12 for drives 1, 2, B34 for drives 3, 4.
  const Eigen::Vector2d& of_drive(int i) const { return i < 2 ? b12 : b34; }
};

/// B12 and B34 of a pose. Real-time safe.
ArmJoints arm_joints(const Geometry& g, const Pose& x);

/// Inverse model: the drive positions of a pose, or nothing where an arm cannot reach
/// (|y_b| ≥ L_i) or the input is not finite. Unique and analytic. Real-time safe.
std::optional<DrivePositions> inverse_kinematics(const Geometry& g, const Pose& x);

/// Which drives a forward solution trusts: all four (least squares) or three of them.
enum class DriveSet { all, without_1, without_2, without_3, without_4 };

/// Forward model. `near` is the previous (or expected) pose: it unwraps θ onto the unlimited
/// turn count and, for three drives, picks the assembly mode (the one whose θ is nearest
/// near's). With all four drives it is the least-squares pose, min Σ (q_i(x) − q_i)², seeded
/// by the closed form; with three it is seeded from those three alone (the skipped drive's
/// reading plays no part) and solves them exactly. On a
/// perfect robot every set gives the same pose. Nothing where the drive positions are
/// not those of any pose. Real-time safe (fixed number of Gauss–Newton steps).
std::optional<Pose> forward_kinematics(const Geometry& g, const DrivePositions& q, const Pose& near,
                                       DriveSet set = DriveSet::all);

/// The paper's closed form from all four drives: B12 from (q1, q2), B34 from (q3, q4),
/// C their midpoint, θ = atan2(B34 − B12) unwrapped next to `near_theta`. Exact on a
/// perfect robot; the seed of forward_kinematics with all four drives. Real-time safe.
std::optional<Pose> forward_kinematics_closed_form(const Geometry& g, const DrivePositions& q,
                                                   double near_theta);

/// θ moved by whole turns to lie within π of `near`.
double unwrap_angle(double theta, double near);

}  // namespace archi
