#include "archi/motion/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "archi/model/jacobian.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

const std::vector<Segment>& non_empty(const std::vector<Segment>& motion) {
  if (motion.empty()) throw std::invalid_argument("a motion needs at least one segment");
  return motion;
}

}  // namespace

MotionSimulation::MotionSimulation(const MachineConfig& config, std::span<const Segment> motion,
                                   double settle_time)
    : config_(config),
      motion_(motion.begin(), motion.end()),
      duration_(archi::motion_duration(non_empty(motion_))),
      controller_(config.machine, config.control),
      drives_(config, motion_.front().start) {
  const double period = config.control.period;
  last_tick_ =
      static_cast<long>(std::ceil((duration_ + std::max(0.0, settle_time)) / period - 1e-9));
  controller_.reset(motion_.front().start);
}

double MotionSimulation::time() const {
  return static_cast<double>(tick_) * config_.control.period;
}

Setpoint MotionSimulation::setpoint(double t) const {
  for (const Segment& s : motion_) {
    if (t < s.duration) return sample(s, t);
    t -= s.duration;
  }
  return sample(motion_.back(), motion_.back().duration);
}

const TickSample& MotionSimulation::tick() {
  const Plant& plant = drives_.plant();
  TickSample& s = sample_;
  s.time = time();
  s.desired = setpoint(s.time);
  s.actual = plant.pose();
  s.actual_velocity = plant.velocity();
  s.actual_acceleration = plant.acceleration();
  s.drive_velocities = plant.drive_velocities();
  s.applied = plant.drive_forces();

  const DriveReadout readout = drives_.read();
  const ControlStep step = controller_.step(readout.position, s.desired, config_.control.period);
  drives_.write(step.forces);

  s.pose_valid = step.pose_valid;
  s.measured = step.measured;
  s.measured_velocity = step.measured_velocity;
  s.error = step.error;
  s.encoders = readout.position;
  s.distributed = step.distribution.forces - step.friction;
  s.command = step.forces;
  s.internal = step.distribution.internal;
  s.internal_wrench.setZero();
  if (step.pose_valid) {
    const auto jm = jacobian(config_.machine.geometry, step.measured);
    const auto jm_true = jacobian(plant.machine().geometry, s.actual);
    if (jm && jm_true) s.internal_wrench = jm_true->transpose() * (s.internal * null_vector(*jm));
  }
  s.strategy = controller_.strategy();
  s.saturated = step.saturated;

  SimulationPeaks& p = peaks_;
  p.max_drive_force = std::max(p.max_drive_force, s.command.cwiseAbs().maxCoeff());
  p.max_distributed_force = std::max(p.max_distributed_force, s.distributed.cwiseAbs().maxCoeff());
  if (tick_ > 0)
    p.max_force_step =
        std::max(p.max_force_step, (s.command - last_command_).cwiseAbs().maxCoeff());
  last_command_ = s.command;
  p.max_internal = std::max(p.max_internal, std::abs(s.internal));
  p.max_internal_wrench = p.max_internal_wrench.cwiseMax(s.internal_wrench.cwiseAbs());
  if (s.pose_valid) p.max_error = p.max_error.cwiseMax(s.error.cwiseAbs());
  p.max_true_error = p.max_true_error.cwiseMax((s.desired.pose - s.actual).cwiseAbs());
  p.peak_drive_speed = std::max(p.peak_drive_speed, s.drive_velocities.cwiseAbs().maxCoeff());
  p.peak_nacelle_speed = std::max(p.peak_nacelle_speed, s.actual_velocity.head<2>().norm());
  p.peak_angular_speed = std::max(p.peak_angular_speed, std::abs(s.actual_velocity.z()));
  p.peak_nacelle_acceleration =
      std::max(p.peak_nacelle_acceleration, s.actual_acceleration.head<2>().norm());
  p.saturated_ticks += s.saturated ? 1 : 0;
  p.invalid_pose_ticks += s.pose_valid ? 0 : 1;
  ++tick_;
  return s;
}

SimulationResult simulate(const MachineConfig& config, std::span<const Segment> motion,
                          const SimulationOptions& options) {
  if (motion.empty()) throw std::invalid_argument("a motion needs at least one segment");
  SimulationResult result;
  result.plan = check_plan(config.machine, config.control, motion);
  if (!result.plan.ok) return result;
  MotionSimulation sim(config, motion, options.settle_time);
  if (options.record)
    result.samples.reserve(static_cast<std::size_t>(
        std::ceil((sim.motion_duration() + options.settle_time) / config.control.period) + 2));
  while (!sim.done()) {
    const TickSample& s = sim.tick();
    result.plant_faults |= sim.drives().plant().faults();
    if (options.record) result.samples.push_back(s);
  }
  result.peaks = sim.peaks();
  return result;
}

SimulationResult simulate(const MachineConfig& config, const Segment& segment,
                          const SimulationOptions& options) {
  return simulate(config, std::span<const Segment>(&segment, 1), options);
}

}  // namespace archi
