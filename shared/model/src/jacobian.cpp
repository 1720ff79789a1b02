#include "archi/model/jacobian.hpp"

#include <cmath>

#include <Eigen/LU>

#include "archi/model/kinematics.hpp"

namespace archi {
namespace {

// ∂B/∂θ for B12 (sign −1) and B34 (sign +1): ±d·(−sin θ, cos θ).
Eigen::Vector2d joint_rate_per_theta(const Geometry& g, double theta, int drive) {
  const double side = drive < 2 ? -1.0 : 1.0;
  return side * g.half_width * Eigen::Vector2d(-std::sin(theta), std::cos(theta));
}

}  // namespace

std::optional<Jacobian> jacobian(const Geometry& g, const Pose& x) {
  if (!x.allFinite()) return std::nullopt;
  const ArmJoints b = arm_joints(g, x);
  Jacobian jm;
  for (int i = 0; i < kDrives; ++i) {
    const Eigen::Vector2d& bi = b.of_drive(i);
    const double s2 = g.arm_length[i] * g.arm_length[i] - bi.y() * bi.y();
    if (!(s2 > 0.0)) return std::nullopt;
    const double r = bi.y() / std::sqrt(s2);  // y_b / s_i
    const Eigen::Vector2d db = joint_rate_per_theta(g, x.z(), i);
    jm.row(i) << 1.0, -kDriveSide[i] * r, db.x() - kDriveSide[i] * r * db.y();
  }
  return jm;
}

std::optional<Jacobian> jacobian_derivative(const Geometry& g, const Pose& x, const PoseRate& xd) {
  if (!x.allFinite() || !xd.allFinite()) return std::nullopt;
  const ArmJoints b = arm_joints(g, x);
  const double theta_rate = xd.z();
  Jacobian jd;
  for (int i = 0; i < kDrives; ++i) {
    const Eigen::Vector2d& bi = b.of_drive(i);
    const double l2 = g.arm_length[i] * g.arm_length[i];
    const double s2 = l2 - bi.y() * bi.y();
    if (!(s2 > 0.0)) return std::nullopt;
    const double s = std::sqrt(s2);
    const double r = bi.y() / s;
    const Eigen::Vector2d db = joint_rate_per_theta(g, x.z(), i);  // ∂B/∂θ
    const double yb_rate = xd.y() + db.y() * theta_rate;           // ẏ_b
    const double r_rate = l2 / (s2 * s) * yb_rate;                 // d(y_b/s)/dt = L²/s³ ẏ_b
    // d(∂B/∂θ)/dt = ∂²B/∂θ² θ̇, and ∂²B/∂θ² = −(B − C).
    const Eigen::Vector2d bc = bi - x.head<2>();
    const Eigen::Vector2d db_rate = -bc * theta_rate;
    jd.row(i) << 0.0, -kDriveSide[i] * r_rate,
        db_rate.x() - kDriveSide[i] * (r_rate * db.y() + r * db_rate.y());
  }
  return jd;
}

DriveVector null_vector(const Jacobian& jm, bool* singular) {
  // Generalised cross product of the three columns of J_m: k_i = (−1)^i det(J_m without row i).
  DriveVector k;
  for (int i = 0; i < kDrives; ++i) {
    Eigen::Matrix3d minor;
    for (int r = 0, row = 0; r < kDrives; ++r)
      if (r != i) minor.row(row++) = jm.row(r);
    k(i) = (i % 2 == 0 ? 1.0 : -1.0) * minor.determinant();
  }
  // A rank-deficient (or non-finite) J_m has no one-dimensional kernel: zero, and say so,
  // rather than 0/0. The cofactors of a reachable pose are of the order of d (0.055 m).
  const double norm = k.norm();
  const bool degenerate = !(norm > kSingularNullVectorNorm) || !std::isfinite(norm);
  if (singular) *singular = degenerate;
  return degenerate ? DriveVector(DriveVector::Zero()) : DriveVector(k / norm);
}

PoseRate pose_rate(const Jacobian& jm, const DriveVelocities& qd) {
  const Eigen::Matrix3d normal = jm.transpose() * jm;
  return normal.inverse() * (jm.transpose() * qd);
}

}  // namespace archi
