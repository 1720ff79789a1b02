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

namespace {

// The seed of a 3-drive forward model, from the three trusted drives only. The sub-robot with
// both drives trusted gives its joint by the closed form; the other joint lies on the circle
// of radius 2d about it (the nacelle) and on the circle of radius L_i about its trusted
// drive's carriage: two points at most, the two assembly modes. Of those below the rails and
// on drive i's side of its carriage (the inverse model's branch), the one whose θ is nearest
// near's. The two modes turn the nacelle about the trusted joint, so they differ in θ by far
// more than in position: θ alone tells them apart best.
std::optional<Pose> three_drive_seed(const Geometry& g, const DrivePositions& q, const Pose& near,
                                     int skipped) {
  const int trusted_sub = skipped < 2 ? 1 : 0;  // the sub-robot without the skipped drive
  const int i = skipped ^ 1;                    // the skipped drive's partner: trusted
  const int a = 2 * trusted_sub;
  const double qa = q(a) + g.drive_offset[a], qb = q(a + 1) + g.drive_offset[a + 1];
  const double la = g.arm_length[a], lb = g.arm_length[a + 1];
  if (!(qb > qa)) return std::nullopt;
  const double xt = 0.5 * (qa + qb) + (la * la - lb * lb) / (2.0 * (qb - qa));
  const double depth2 = la * la - (xt - qa) * (xt - qa);
  if (!(depth2 > 0.0)) return std::nullopt;
  const Eigen::Vector2d bt(xt, -std::sqrt(depth2));
  // Circle (bt, 2d) ∩ circle (p, L_i).
  const Eigen::Vector2d p(q(i) + g.drive_offset[i], 0.0);
  const double r1 = 2.0 * g.half_width, r2 = g.arm_length[i];
  const Eigen::Vector2d dp = p - bt;
  const double dist = dp.norm();
  if (!(dist > 0.0)) return std::nullopt;
  const double along = (r1 * r1 - r2 * r2 + dist * dist) / (2.0 * dist);
  const double h2 = r1 * r1 - along * along;
  if (!(h2 >= 0.0)) return std::nullopt;
  const Eigen::Vector2d e = dp / dist, n(-e.y(), e.x());
  std::optional<Pose> best;
  double best_distance = 0.0;
  for (const double side : {-1.0, 1.0}) {
    const Eigen::Vector2d bo = bt + along * e + side * std::sqrt(h2) * n;
    if (!(bo.y() < 0.0) || !(-kDriveSide[i] * (bo.x() - p.x()) >= 0.0)) continue;
    const Eigen::Vector2d& b12 = trusted_sub == 1 ? bo : bt;
    const Eigen::Vector2d& b34 = trusted_sub == 1 ? bt : bo;
    const Eigen::Vector2d c = 0.5 * (b12 + b34), u = b34 - b12;
    const double theta = unwrap_angle(std::atan2(u.y(), u.x()), near.z());
    const double distance = std::abs(theta - near.z());
    if (best && distance >= best_distance) continue;
    best = Pose(c.x(), c.y(), theta);
    best_distance = distance;
  }
  return best;
}

}  // namespace

std::optional<Pose> forward_kinematics(const Geometry& g, const DrivePositions& q, const Pose& near,
                                       DriveSet set) {
  if (!near.allFinite() || !q.allFinite()) return std::nullopt;
  const int skipped = static_cast<int>(set) - 1;  // −1: all four drives
  // All four: the closed form. Three: from those three alone, in the mode nearest `near`, so
  // that the skipped drive's reading, however wrong, plays no part.
  auto x = skipped < 0 ? forward_kinematics_closed_form(g, q, near.z())
                       : three_drive_seed(g, q, near, skipped);
  if (!x) return std::nullopt;
  // Gauss–Newton on the inverse model: x ← x − J⁺ r. From either seed it converges to
  // machine precision in two or three steps; a fixed count keeps it real-time.
  constexpr int kSteps = 5;
  for (int step = 0; step < kSteps; ++step) {
    const auto res = residual(g, q, *x, skipped);
    if (!res) return std::nullopt;
    const Eigen::Matrix3d normal = res->j.transpose() * res->j;
    *x -= normal.inverse() * (res->j.transpose() * res->r);
  }
  const auto res = residual(g, q, *x, skipped);
  // A set of three solves exactly; all four must leave only the robot's imperfection.
  if (!res || !res->r.allFinite() || !x->allFinite()) return std::nullopt;
  if (skipped >= 0 && res->r.cwiseAbs().maxCoeff() > 1e-9) return std::nullopt;
  return x;
}

}  // namespace archi
