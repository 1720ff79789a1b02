#include "archi/model/compliant_dynamics.hpp"

#include <cmath>

#include "archi/model/kinematics.hpp"

namespace archi {
namespace {

// ∂B/∂θ of drive i's joint: B12 = C − d·u turns as (d sinθ, −d cosθ), B34 = C + d·u as its
// opposite.
Eigen::Vector2d joint_turn_rate(const Geometry& g, double theta, int i) {
  const double side = i < 2 ? -1.0 : 1.0;
  return side * g.half_width * Eigen::Vector2d(-std::sin(theta), std::cos(theta));
}

// r_i = B_i − P_i for the four arms.
Eigen::Matrix<double, 2, kDrives> arm_vectors(const Geometry& g, const Pose& x,
                                              const DrivePositions& c) {
  const ArmJoints b = arm_joints(g, x);
  Eigen::Matrix<double, 2, kDrives> r;
  for (int i = 0; i < kDrives; ++i) r.col(i) = b.of_drive(i) - Eigen::Vector2d(c(i), 0.0);
  return r;
}

}  // namespace

ArmForces arm_forces(const Geometry& g, const ArmSpring& spring, const CompliantState& s) {
  const Eigen::Matrix<double, 2, kDrives> r = arm_vectors(g, s.x, s.c);
  ArmForces out;
  for (int i = 0; i < kDrives; ++i) {
    const double length = r.col(i).norm();
    const Eigen::Vector2d e = r.col(i) / length;
    const Eigen::Vector2d turn = joint_turn_rate(g, s.x.z(), i);
    const Eigen::Vector3d de_dx(e.x(), e.y(), e.dot(turn));  // (e_iᵀ J_B,i)ᵀ
    out.elongation(i) = length - g.arm_length[i];
    out.elongation_rate(i) = de_dx.dot(s.xd) - e.x() * s.cd(i);
    out.tension(i) = spring.stiffness * out.elongation(i) + spring.damping * out.elongation_rate(i);
    out.nacelle -= out.tension(i) * de_dx;
    out.carriage(i) = e.x() * out.tension(i);
  }
  return out;
}

double spring_energy(const Geometry& g, double stiffness, const Pose& x, const DrivePositions& c) {
  const Eigen::Matrix<double, 2, kDrives> r = arm_vectors(g, x, c);
  double energy = 0.0;
  for (int i = 0; i < kDrives; ++i) {
    const double e = r.col(i).norm() - g.arm_length[i];
    energy += 0.5 * stiffness * e * e;
  }
  return energy;
}

double kinetic_energy(const Inertia& in, const PoseRate& xd, const DriveVelocities& cd) {
  return 0.5 * (in.nacelle_mass * xd.head<2>().squaredNorm() +
                in.nacelle_inertia * xd.z() * xd.z() + in.drive_mass * cd.squaredNorm());
}

}  // namespace archi
