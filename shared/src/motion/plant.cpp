#include "archi/plant/plant.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "archi/model/dynamics.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/model/kinematics.hpp"

namespace archi {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Machine true_machine(const MachineConfig& config) {
  Machine m = config.machine;
  for (int i = 0; i < kDrives; ++i) {
    m.geometry.arm_length[i] += config.plant.arm_length_error[i];
    m.geometry.drive_offset[i] += config.plant.drive_offset[i];
  }
  return m;
}

// The integration step. Integrator: classical RK4 on (x, ẋ, work, friction loss), the drive
// force command held over the tick (zero-order hold) and the amplifier force taken from the
// exact solution of its first-order lag, so the lag adds no stiffness whatever its time
// constant (0 included). RK4 rather than semi-implicit Euler because the energy balance is a
// test of the model: its error is O(h⁴) (measured: ×1/21 per halving), 4e-11 J of the paper
// move's 14 J at the default 50 µs step. The stiffest mode left is the smoothed Coulomb
// friction, rate at most (F_c / v_s + b) / m_d (a carriage alone); the step is kept below its
// inverse, well inside RK4's stability region (|hλ| < 2.78).
double max_step(const MachineConfig& c) {
  const Inertia& in = c.machine.inertia;
  const double friction_rate =
      (in.coulomb_friction / kFrictionSmoothingSpeed + in.viscous_friction) / in.drive_mass;
  const double tick_step = c.control.period / std::max(1, c.plant.substeps);
  return friction_rate > 0.0 ? std::min(tick_step, 1.0 / friction_rate) : tick_step;
}

}  // namespace

Plant::Plant(const MachineConfig& config, const Pose& start)
    : machine_(true_machine(config)),
      settings_(config.plant),
      gravity_(config.plant.gravity ? kStandardGravity : 0.0),
      max_step_(max_step(config)),
      x_(start) {
  if (!inverse_kinematics(machine_.geometry, start) || !jacobian(machine_.geometry, start))
    throw std::invalid_argument(
        "the simulated machine cannot start at this pose: an arm does "
        "not reach it; start inside the workspace");
}

void Plant::command(const DriveForces& forces) {
  const double limit = machine_.limits.drive_force;
  // A NaN command is what a broken controller sends; the amplifier sees it as zero.
  target_ = forces.unaryExpr(
      [limit](double f) { return std::isfinite(f) ? std::clamp(f, -limit, limit) : 0.0; });
}

DriveForces Plant::amplifier_force(double t) const {
  DriveForces target = enabled_ ? target_ : DriveForces::Zero();
  const double tau = settings_.amplifier_time_constant;
  if (!(tau > 0.0)) return target;
  return target + (force_ - target) * std::exp(-t / tau);
}

Plant::Rate Plant::derivative(const State& s, const DriveForces& force) const {
  const auto jm = jacobian(machine_.geometry, s.x);
  const auto jd = jacobian_derivative(machine_.geometry, s.x, s.xd);
  if (!jm || !jd) return Rate{PoseRate::Zero(), PoseRate::Zero(), 0.0, 0.0, false};
  const DriveVelocities qd = *jm * s.xd;
  return Rate{s.xd, forward_dynamics(machine_.inertia, *jm, *jd, s.xd, force, gravity_),
              force.dot(qd), friction(machine_.inertia, qd).dot(qd), true};
}

void Plant::step(double h) {
  const State s0{x_, xd_, work_, loss_};
  auto advanced = [](const State& s, const Rate& r, double dt) {
    return State{s.x + dt * r.xd, s.xd + dt * r.xdd, s.work + dt * r.power, s.loss + dt * r.loss};
  };
  const DriveForces f0 = amplifier_force(0.0), fm = amplifier_force(0.5 * h),
                    f1 = amplifier_force(h);
  const Rate k1 = derivative(s0, f0);
  const Rate k2 = derivative(advanced(s0, k1, 0.5 * h), fm);
  const Rate k3 = derivative(advanced(s0, k2, 0.5 * h), fm);
  const Rate k4 = derivative(advanced(s0, k3, h), f1);
  const double w = h / 6.0;
  const Pose x = x_ + w * (k1.xd + 2.0 * k2.xd + 2.0 * k3.xd + k4.xd);
  const PoseRate xd = xd_ + w * (k1.xdd + 2.0 * k2.xdd + 2.0 * k3.xdd + k4.xdd);
  force_ = f1;
  if (!(k1.ok && k2.ok && k3.ok && k4.ok && x.allFinite() && xd.allFinite())) {
    // Arms stretched straight (or the model blew up next to it): hold the last pose at rest.
    faults_ |= static_cast<std::uint32_t>(PlantFault::out_of_reach);
    xd_.setZero();
    xdd_.setZero();
    return;
  }
  x_ = x;
  xd_ = xd;
  work_ += w * (k1.power + 2.0 * k2.power + 2.0 * k3.power + k4.power);
  loss_ += w * (k1.loss + 2.0 * k2.loss + 2.0 * k3.loss + k4.loss);
}

void Plant::advance(double duration) {
  if (!(duration > 0.0)) return;
  const int steps = std::max(1, static_cast<int>(std::ceil(duration / max_step_ - 1e-9)));
  const double h = duration / steps;
  for (int i = 0; i < steps; ++i) {
    if (faults_ & static_cast<std::uint32_t>(PlantFault::out_of_reach)) {
      force_ = amplifier_force(h);  // the amplifiers still follow their command
    } else {
      step(h);
    }
    time_ += h;
  }
  const Rate end = derivative(State{x_, xd_, work_, loss_}, force_);
  xdd_ = end.ok ? end.xdd : PoseRate::Zero();
  faults_ &= ~static_cast<std::uint32_t>(PlantFault::stroke);
  const DrivePositions q = drive_positions();
  for (int i = 0; i < kDrives; ++i)
    if (q(i) < machine_.limits.stroke[i].min || q(i) > machine_.limits.stroke[i].max)
      faults_ |= static_cast<std::uint32_t>(PlantFault::stroke);
}

DrivePositions Plant::drive_positions() const {
  Geometry physical = machine_.geometry;
  physical.drive_offset = {0.0, 0.0, 0.0, 0.0};
  return inverse_kinematics(physical, x_).value_or(DrivePositions::Constant(kNaN));
}

DriveVelocities Plant::drive_velocities() const {
  const auto jm = jacobian(machine_.geometry, x_);
  return jm ? DriveVelocities(*jm * xd_) : DriveVelocities::Zero();
}

DrivePositions Plant::encoder_positions() const {
  const auto q = inverse_kinematics(machine_.geometry, x_);  // true position − encoder offset
  if (!q) return DrivePositions::Constant(kNaN);
  const double res = settings_.encoder_resolution;
  if (!(res > 0.0)) return *q;
  return q->unaryExpr([res](double v) { return std::floor(v / res) * res; });
}

double Plant::kinetic_energy() const {
  return archi::kinetic_energy(machine_, x_, xd_).value_or(0.0);
}

double Plant::potential_energy() const { return machine_.inertia.nacelle_mass * gravity_ * x_.y(); }

}  // namespace archi
