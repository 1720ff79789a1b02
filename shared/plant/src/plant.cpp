#include "archi/plant/plant.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "archi/config/plant_step.hpp"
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
// inverse, well inside RK4's stability region (|hλ| < 2.78). The compliant plant's arms are
// stiffer still; their bound is required of the substeps (plant_step.hpp), not imposed here.
double max_step(const MachineConfig& c) {
  const Inertia& in = c.machine.inertia;
  const double friction_rate =
      (in.coulomb_friction / kFrictionSmoothingSpeed + in.viscous_friction) / in.drive_mass;
  const double tick_step = c.control.period / std::max(1, c.plant.substeps);
  return friction_rate > 0.0 ? std::min(tick_step, 1.0 / friction_rate) : tick_step;
}

// Carriage positions a rigid arm would give: q(x) on the true geometry, no encoder offset.
std::optional<DrivePositions> rigid_carriages(const Geometry& g, const Pose& x) {
  Geometry physical = g;
  physical.drive_offset = {0.0, 0.0, 0.0, 0.0};
  return inverse_kinematics(physical, x);
}

/// The four stages of a classic Runge–Kutta step of length h from s0: k1 at the start, k2 and
/// k3 at the middle, k4 at the end, each with the amplifiers' force at that instant
/// (`force`: start, middle, end). `advanced(s, k, dt)` is s + dt·k. Real-time.
template <class State, class Derivative, class Advanced, class Forces>
auto rk4_stages(const State& s0, double h, Derivative derivative, Advanced advanced,
                const Forces& force) {
  const auto k1 = derivative(s0, force[0]);
  const auto k2 = derivative(advanced(s0, k1, 0.5 * h), force[1]);
  const auto k3 = derivative(advanced(s0, k2, 0.5 * h), force[1]);
  const auto k4 = derivative(advanced(s0, k3, h), force[2]);
  return std::array<decltype(k1), 4>{k1, k2, k3, k4};
}

}  // namespace

Plant::Plant(const MachineConfig& config, const Pose& start)
    : machine_(true_machine(config)),
      settings_(config.plant),
      gravity_(config.plant.gravity ? kStandardGravity : 0.0),
      max_step_(max_step(config)),
      x_(start),
      compliant_(config.plant.arm_stiffness > 0.0),
      spring_{config.plant.arm_stiffness, config.plant.arm_damping},
      noise_source_(config.plant.encoder_noise_seed) {
  if (!inverse_kinematics(machine_.geometry, start) || !jacobian(machine_.geometry, start))
    throw std::invalid_argument(
        "the simulated machine cannot start at this pose: an arm does "
        "not reach it; start inside the workspace");
  const int needed = required_substeps(machine_, settings_, config.control.period);
  if (settings_.substeps < needed)
    throw std::invalid_argument("the simulated arms' springs and dampers need at least " +
                                std::to_string(needed) +
                                " integration substeps per control tick; raise [plant] substeps "
                                "or lower arm_stiffness_N_per_m / arm_damping_Ns_per_m");
  if (compliant_) c_ = *rigid_carriages(machine_.geometry, start);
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
  DriveForces applied = force;
  if (settings_.force_ripple > 0.0) {
    const auto q = rigid_carriages(machine_.geometry, s.x);
    if (!q) return Rate{PoseRate::Zero(), PoseRate::Zero(), 0.0, 0.0, false};
    applied += cogging(*q);
  }
  return Rate{s.xd, forward_dynamics(machine_.inertia, *jm, *jd, s.xd, applied, gravity_),
              force.dot(qd), friction(machine_.inertia, qd).dot(qd), true};
}

DriveForces Plant::cogging(const DrivePositions& c) const {
  const double a = settings_.force_ripple, wavenumber = 2.0 * kPi / settings_.force_ripple_period;
  return c.unaryExpr([a, wavenumber](double ci) { return -a * std::sin(wavenumber * ci); });
}

// The compliant model of compliant_dynamics.hpp: M_n ẍ = arm wrench + G, m_d c̈ = F + cogging −
// friction + arm force; M_n is diagonal and constant, so no solve.
Plant::CompliantRate Plant::derivative(const CompliantStep& s, const DriveForces& force) const {
  const Inertia& in = machine_.inertia;
  const ArmForces arms = archi::arm_forces(machine_.geometry, spring_, s.s);
  const DriveForces fric = friction(in, s.s.cd);
  DriveForces carriage = force - fric + arms.carriage;
  if (settings_.force_ripple > 0.0) carriage += cogging(s.s.c);
  const Wrench nacelle = arms.nacelle + Wrench(0.0, -in.nacelle_mass * gravity_, 0.0);
  CompliantRate r;
  r.d.x = s.s.xd;
  r.d.xd = nacelle.cwiseQuotient(Wrench(in.nacelle_mass, in.nacelle_mass, in.nacelle_inertia));
  r.d.c = s.s.cd;
  r.d.cd = carriage / in.drive_mass;
  r.power = force.dot(s.s.cd);
  r.loss = fric.dot(s.s.cd);
  r.damper = spring_.damping * arms.elongation_rate.squaredNorm();
  return r;
}

void Plant::step(double h, const StepForces& force) {
  const State s0{x_, xd_, work_, loss_};
  auto advanced = [](const State& s, const Rate& r, double dt) {
    return State{s.x + dt * r.xd, s.xd + dt * r.xdd, s.work + dt * r.power, s.loss + dt * r.loss};
  };
  const auto [k1, k2, k3, k4] = rk4_stages(
      s0, h, [this](const State& s, const DriveForces& f) { return derivative(s, f); }, advanced,
      force);
  const double w = h / 6.0;
  const Pose x = x_ + w * (k1.xd + 2.0 * k2.xd + 2.0 * k3.xd + k4.xd);
  const PoseRate xd = xd_ + w * (k1.xdd + 2.0 * k2.xdd + 2.0 * k3.xdd + k4.xdd);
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

void Plant::compliant_step(double h, const StepForces& force) {
  const CompliantStep s0{CompliantState{x_, xd_, c_, cd_}, work_, loss_, damper_loss_};
  auto advanced = [](const CompliantStep& s, const CompliantRate& r, double dt) {
    return CompliantStep{CompliantState{s.s.x + dt * r.d.x, s.s.xd + dt * r.d.xd,
                                        s.s.c + dt * r.d.c, s.s.cd + dt * r.d.cd},
                         s.work + dt * r.power, s.loss + dt * r.loss, s.damper + dt * r.damper};
  };
  const auto [k1, k2, k3, k4] = rk4_stages(
      s0, h, [this](const CompliantStep& s, const DriveForces& f) { return derivative(s, f); },
      advanced, force);
  const double w = h / 6.0;
  auto sum = [w](const auto& a, const auto& b, const auto& c, const auto& d) {
    return w * (a + 2.0 * b + 2.0 * c + d);
  };
  const Pose x = x_ + sum(k1.d.x, k2.d.x, k3.d.x, k4.d.x);
  const PoseRate xd = xd_ + sum(k1.d.xd, k2.d.xd, k3.d.xd, k4.d.xd);
  const DrivePositions c = c_ + sum(k1.d.c, k2.d.c, k3.d.c, k4.d.c);
  const DriveVelocities cd = cd_ + sum(k1.d.cd, k2.d.cd, k3.d.cd, k4.d.cd);
  // The arms must still reach their joints as rigid arms would (|y_b| < L_i), the plant's
  // out_of_reach as on the rigid plant.
  if (!(x.allFinite() && xd.allFinite() && c.allFinite() && cd.allFinite() &&
        inverse_kinematics(machine_.geometry, x))) {
    faults_ |= static_cast<std::uint32_t>(PlantFault::out_of_reach);
    xd_.setZero();
    xdd_.setZero();
    cd_.setZero();
    return;
  }
  x_ = x;
  xd_ = xd;
  c_ = c;
  cd_ = cd;
  work_ += sum(k1.power, k2.power, k3.power, k4.power);
  loss_ += sum(k1.loss, k2.loss, k3.loss, k4.loss);
  damper_loss_ += sum(k1.damper, k2.damper, k3.damper, k4.damper);
}

void Plant::advance(double duration) {
  if (!(duration > 0.0)) return;
  const int steps = std::max(1, static_cast<int>(std::ceil(duration / max_step_ - 1e-9)));
  const double h = duration / steps;
  for (int i = 0; i < steps; ++i) {
    // The amplifiers follow their command whatever the mechanism does.
    const StepForces force{amplifier_force(0.0), amplifier_force(0.5 * h), amplifier_force(h)};
    const bool held = faults_ & static_cast<std::uint32_t>(PlantFault::out_of_reach);
    if (!held) {  // out of reach, the plant holds its pose at rest: nothing to integrate
      if (compliant_)
        compliant_step(h, force);
      else
        step(h, force);
    }
    force_ = force[2];
    time_ += h;
  }
  if (compliant_) {
    const bool failed = faults_ & static_cast<std::uint32_t>(PlantFault::out_of_reach);
    const CompliantRate end =
        derivative(CompliantStep{CompliantState{x_, xd_, c_, cd_}, 0.0, 0.0, 0.0}, force_);
    xdd_ = failed ? PoseRate::Zero() : end.d.xd;
  } else {
    const Rate end = derivative(State{x_, xd_, work_, loss_}, force_);
    xdd_ = end.ok ? end.xdd : PoseRate::Zero();
  }
  if (settings_.encoder_noise > 0.0)
    for (int i = 0; i < kDrives; ++i) noise_(i) = settings_.encoder_noise * noise_source_.next();
  faults_ &= ~static_cast<std::uint32_t>(PlantFault::stroke);
  const DrivePositions q = drive_positions();
  for (int i = 0; i < kDrives; ++i)
    if (q(i) < machine_.limits.stroke[i].min || q(i) > machine_.limits.stroke[i].max)
      faults_ |= static_cast<std::uint32_t>(PlantFault::stroke);
}

DrivePositions Plant::drive_positions() const {
  if (compliant_) return c_;
  return rigid_carriages(machine_.geometry, x_).value_or(DrivePositions::Constant(kNaN));
}

DriveVelocities Plant::drive_velocities() const {
  if (compliant_) return cd_;
  const auto jm = jacobian(machine_.geometry, x_);
  return jm ? DriveVelocities(*jm * xd_) : DriveVelocities::Zero();
}

DrivePositions Plant::encoder_positions() const {
  // True position − encoder offset.
  DrivePositions q;
  if (compliant_) {
    for (int i = 0; i < kDrives; ++i) q(i) = c_(i) - machine_.geometry.drive_offset[i];
  } else {
    const auto rigid = inverse_kinematics(machine_.geometry, x_);
    if (!rigid) return DrivePositions::Constant(kNaN);
    q = *rigid;
  }
  if (settings_.encoder_noise > 0.0) q += noise_;
  const double res = settings_.encoder_resolution;
  if (!(res > 0.0)) return q;
  return q.unaryExpr([res](double v) { return std::floor(v / res) * res; });
}

ArmForces Plant::arm_forces() const {
  if (!compliant_) return ArmForces{};
  return archi::arm_forces(machine_.geometry, spring_, CompliantState{x_, xd_, c_, cd_});
}

double Plant::kinetic_energy() const {
  if (compliant_) return archi::kinetic_energy(machine_.inertia, xd_, cd_);
  return archi::kinetic_energy(machine_, x_, xd_).value_or(0.0);
}

double Plant::potential_energy() const {
  double cogging = 0.0;
  if (settings_.force_ripple > 0.0) {
    const double p = settings_.force_ripple_period, a = settings_.force_ripple;
    const DrivePositions c = drive_positions();
    for (int i = 0; i < kDrives; ++i)
      cogging += a * p / (2.0 * kPi) * (1.0 - std::cos(2.0 * kPi * c(i) / p));
  }
  return machine_.inertia.nacelle_mass * gravity_ * x_.y() + cogging;
}

double Plant::spring_energy() const {
  return compliant_ ? archi::spring_energy(machine_.geometry, spring_.stiffness, x_, c_) : 0.0;
}

}  // namespace archi
