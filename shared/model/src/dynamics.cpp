#include "archi/model/dynamics.hpp"

#include <Eigen/LU>
#include <cmath>

#include "archi/model/jacobian.hpp"

namespace archi {
namespace {

Eigen::Matrix3d nacelle_mass(const Inertia& in) {
  return Eigen::Vector3d(in.nacelle_mass, in.nacelle_mass, in.nacelle_inertia).asDiagonal();
}

Wrench gravity_wrench(const Inertia& in, double gravity) {
  return Wrench(0.0, -in.nacelle_mass * gravity, 0.0);
}

}  // namespace

std::optional<Eigen::Matrix3d> mass_matrix(const Machine& machine, const Pose& x) {
  const auto jm = jacobian(machine.geometry, x);
  if (!jm) return std::nullopt;
  return nacelle_mass(machine.inertia) + machine.inertia.drive_mass * jm->transpose() * *jm;
}

std::optional<Wrench> bias_wrench(const Machine& machine, const Pose& x, const PoseRate& xd) {
  const auto jm = jacobian(machine.geometry, x);
  const auto jd = jacobian_derivative(machine.geometry, x, xd);
  if (!jm || !jd) return std::nullopt;
  return machine.inertia.drive_mass * jm->transpose() * (*jd * xd);
}

std::optional<Wrench> inverse_dynamics(const Machine& machine, const Pose& x, const PoseRate& xd,
                                       const PoseRate& xdd, double gravity) {
  const auto m = mass_matrix(machine, x);
  const auto bias = bias_wrench(machine, x, xd);
  if (!m || !bias || !xdd.allFinite()) return std::nullopt;
  return Wrench(*m * xdd + *bias - gravity_wrench(machine.inertia, gravity));
}

std::optional<PoseRate> forward_dynamics(const Machine& machine, const Pose& x, const PoseRate& xd,
                                         const DriveForces& forces, double gravity) {
  const auto jm = jacobian(machine.geometry, x);
  const auto jd = jacobian_derivative(machine.geometry, x, xd);
  if (!jm || !jd || !forces.allFinite()) return std::nullopt;
  return forward_dynamics(machine.inertia, *jm, *jd, xd, forces, gravity);
}

PoseRate forward_dynamics(const Inertia& in, const Jacobian& jm, const Jacobian& jm_rate,
                          const PoseRate& xd, const DriveForces& forces, double gravity) {
  const DriveVelocities qd = jm * xd;
  const Eigen::Matrix3d m = nacelle_mass(in) + in.drive_mass * jm.transpose() * jm;
  const Wrench rhs = jm.transpose() * (forces - friction(in, qd) - in.drive_mass * (jm_rate * xd)) +
                     gravity_wrench(in, gravity);
  // M is symmetric positive definite (M_n > 0), so always invertible: Eigen's closed-form 3×3
  // inverse.
  return m.inverse() * rhs;
}

double friction(const Inertia& inertia, double qd) {
  return inertia.coulomb_friction * std::tanh(qd / kFrictionSmoothingSpeed) +
         inertia.viscous_friction * qd;
}

DriveForces friction(const Inertia& inertia, const DriveVelocities& qd) {
  DriveForces f;
  for (int i = 0; i < kDrives; ++i) f(i) = friction(inertia, qd(i));
  return f;
}

std::optional<double> kinetic_energy(const Machine& machine, const Pose& x, const PoseRate& xd) {
  const auto m = mass_matrix(machine, x);
  if (!m) return std::nullopt;
  return 0.5 * xd.dot(*m * xd);
}

}  // namespace archi
