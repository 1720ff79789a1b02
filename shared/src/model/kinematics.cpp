#include "archi/model/kinematics.hpp"

#include <cmath>

#include <Eigen/LU>

#include "archi/model/jacobian.hpp"

namespace archi {
namespace {

// q_i(x) − q_i for the drives of `set`, and its Jacobian, for Gauss–Newton.
struct Residual {
  DriveVector r = DriveVector::Zero();
  Jacobian j = Jacobian::Zero();
};

std::optional<Residual> residual(const Geometry& g, const DrivePositions& q, const Pose& x,
                                 int skipped) {
  const auto qx = inverse_kinematics(g, x);
  const auto jm = jacobian(g, x);
  if (!qx || !jm) return std::nullopt;
  Residual res{*qx - q, *jm};
  if (skipped >= 0) {
    res.r(skipped) = 0.0;
    res.j.row(skipped).setZero();
  }
  return res;
}

}  // namespace

double unwrap_angle(double theta, double near) {
  return near + std::remainder(theta - near, 2.0 * kPi);
}

ArmJoints arm_joints(const Geometry& g, const Pose& x) {
  const Eigen::Vector2d c = x.head<2>();
  const Eigen::Vector2d du = g.half_width * Eigen::Vector2d(std::cos(x.z()), std::sin(x.z()));
  return {c - du, c + du};
}

std::optional<DrivePositions> inverse_kinematics(const Geometry& g, const Pose& x) {
  if (!x.allFinite()) return std::nullopt;
  const ArmJoints b = arm_joints(g, x);
  DrivePositions q;
  for (int i = 0; i < kDrives; ++i) {
    const Eigen::Vector2d& bi = b.of_drive(i);
    const double s2 = g.arm_length[i] * g.arm_length[i] - bi.y() * bi.y();
    if (!(s2 > 0.0)) return std::nullopt;
    q(i) = bi.x() + kDriveSide[i] * std::sqrt(s2) - g.drive_offset[i];
  }
  return q;
}

std::optional<Pose> forward_kinematics_closed_form(const Geometry& g, const DrivePositions& q,
                                                   double near_theta) {
  if (!q.allFinite() || !std::isfinite(near_theta)) return std::nullopt;
  // Each sub-robot is a two-arm 2-dof robot: its joint is where the circles of its two
  // arms, centred on their drives, meet below the rails.
  Eigen::Vector2d b[2];
  for (int s = 0; s < 2; ++s) {
    const int i = 2 * s;
    const double qi = q(i) + g.drive_offset[i];
    const double qj = q(i + 1) + g.drive_offset[i + 1];
    const double li = g.arm_length[i], lj = g.arm_length[i + 1];
    if (!(qj > qi)) return std::nullopt;
    const double xb = 0.5 * (qi + qj) + (li * li - lj * lj) / (2.0 * (qj - qi));
    const double depth2 = li * li - (xb - qi) * (xb - qi);
    if (!(depth2 > 0.0)) return std::nullopt;
    b[s] = Eigen::Vector2d(xb, -std::sqrt(depth2));
  }
  const Eigen::Vector2d c = 0.5 * (b[0] + b[1]);
  const Eigen::Vector2d u = b[1] - b[0];
  return Pose(c.x(), c.y(), unwrap_angle(std::atan2(u.y(), u.x()), near_theta));
}

std::optional<Pose> forward_kinematics(const Geometry& g, const DrivePositions& q,
                                       const Pose& near, DriveSet set) {
  if (!near.allFinite()) return std::nullopt;
  auto x = forward_kinematics_closed_form(g, q, near.z());
  if (!x) return std::nullopt;
  const int skipped = static_cast<int>(set) - 1;  // −1: all four drives
  // Gauss–Newton on the inverse model: x ← x − J⁺ r. From the closed-form seed it converges
  // to machine precision in two or three steps; a fixed count keeps it real-time.
  constexpr int kSteps = 5;
  for (int step = 0; step < kSteps; ++step) {
    const auto res = residual(g, q, *x, skipped);
    if (!res) return std::nullopt;
    const Eigen::Matrix3d normal = res->j.transpose() * res->j;
    *x -= normal.inverse() * (res->j.transpose() * res->r);
  }
  const auto res = residual(g, q, *x, skipped);
  // A set of three solves exactly; all four must leave only the robot's imperfection.
  if (!res || !res->r.allFinite()) return std::nullopt;
  if (skipped >= 0 && res->r.cwiseAbs().maxCoeff() > 1e-9) return std::nullopt;
  return x;
}

}  // namespace archi
