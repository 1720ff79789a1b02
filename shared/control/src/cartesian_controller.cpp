#include "archi/control/cartesian_controller.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "archi/model/dynamics.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/model/kinematics.hpp"
#include "archi/model/three_drive_statics.hpp"

namespace archi {
namespace {

// Blend weight of the new strategy at progress p ∈ [0, 1]: a half cosine, so that the drive
// forces change without a step and their rate without a step too.
double blend_weight(double p) { return 0.5 - 0.5 * std::cos(kPi * p); }

Eigen::Vector3d as_vector(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

}  // namespace

bool CartesianController::Choice::operator==(const Choice& other) const {
  // The preload only means something to the two-arm strategy.
  return strategy == other.strategy && (strategy != Strategy::two_arm || preload == other.preload);
}

CartesianController::CartesianController(const Machine& machine, const ControlSettings& settings)
    : machine_(machine),
      settings_(settings),
      active_(machine, settings.continuity_slack, settings.lambda_rate),
      previous_(machine, settings.continuity_slack, settings.lambda_rate),
      choice_{settings.strategy, settings.preload},
      previous_choice_(choice_),
      pending_choice_(choice_) {}

void CartesianController::reset(const Pose& pose) {
  pose_ = pose;
  have_previous_q_ = false;
  velocity_.setZero();
  if (pending_) choice_ = pending_choice_;
  pending_ = false;
  blend_ = 1.0;
  active_.reset();
  previous_.reset();
}

void CartesianController::start_blend(const Choice& next) {
  if (!(settings_.strategy_blend_time > 0.0)) {
    choice_ = next;
    return;
  }
  std::swap(active_, previous_);  // the one being left keeps its λ history
  active_.reset();
  previous_choice_ = choice_;
  choice_ = next;
  blend_ = 0.0;
}

void CartesianController::select_strategy(Strategy strategy, double preload) {
  if (!std::isfinite(preload)) return;
  const Choice next{strategy, preload};
  if (blend_ >= 1.0) {
    if (!(next == choice_)) start_blend(next);
    return;
  }
  // During a blend: going back runs the same blend backwards from where it is; anything else
  // waits for the blend to end.
  if (next == previous_choice_) {
    std::swap(active_, previous_);
    std::swap(choice_, previous_choice_);
    blend_ = 1.0 - blend_;
    pending_ = false;
  } else {
    pending_ = !(next == choice_);
    pending_choice_ = next;
  }
}

Strategy CartesianController::strategy() const {
  return pending_ ? pending_choice_.strategy : choice_.strategy;
}

double CartesianController::preload() const {
  return pending_ ? pending_choice_.preload : choice_.preload;
}

void CartesianController::use_three_drives(int failed) {
  // The velocity estimate goes on: the previous readings of the three drives are still good.
  failed_ = failed >= 0 && failed < kDrives ? failed : -1;
}

void CartesianController::set_gains(const std::array<double, 3>& kp,
                                    const std::array<double, 3>& kd) {
  settings_.kp = kp;
  settings_.kd = kd;
}

void CartesianController::distribute(const Pose& x, const Jacobian& jm, ControlStep& out,
                                     double dt) {
  // Under the selected strategy, blended with the previous one after a change.
  const DriveForces& friction_ff = out.friction;
  out.distribution =
      active_.distribute(choice_.strategy, x, jm, out.wrench, choice_.preload, friction_ff);
  if (blend_ < 1.0) {
    const Distribution left = previous_.distribute(previous_choice_.strategy, x, jm, out.wrench,
                                                   previous_choice_.preload, friction_ff);
    blend_ = std::min(1.0, blend_ + dt / settings_.strategy_blend_time);
    const double w = blend_weight(blend_);
    Distribution& d = out.distribution;
    d.forces = (1.0 - w) * left.forces + w * d.forces;
    d.internal = null_vector(jm).dot(d.forces - friction_ff);
    d.peak = d.forces.cwiseAbs().maxCoeff();
    d.exceeds_limit = d.peak > machine_.limits.drive_force;
    if (blend_ >= 1.0 && pending_) {
      pending_ = false;
      start_blend(pending_choice_);
    }
  }
}

ControlStep CartesianController::step(const DrivePositions& q, const Setpoint& setpoint,
                                      double dt) {
  if (!(dt > 0.0 && std::isfinite(dt))) dt = settings_.period;
  ControlStep out;
  const Geometry& g = machine_.geometry;
  constexpr DriveSet kWithout[kDrives] = {DriveSet::without_1, DriveSet::without_2,
                                          DriveSet::without_3, DriveSet::without_4};
  const bool three = failed_ >= 0;
  const auto x = forward_kinematics(g, q, pose_, three ? kWithout[failed_] : DriveSet::all);
  const auto jm = x ? jacobian(g, *x) : std::nullopt;
  if (!jm || !setpoint.pose.allFinite() || !setpoint.velocity.allFinite() ||
      !setpoint.acceleration.allFinite()) {
    have_previous_q_ = false;  // the velocity estimate starts again with the next good pose
    return out;
  }
  out.pose_valid = true;
  out.measured = *x;

  // ẋ = J_m⁺ q̇ (paper eq. 2) from the differentiated encoders. At 1 µm and 500 µs the
  // quantisation noise is ~2 mm/s per drive, a few newtons through kd: no filter, no lag.
  const DriveVelocities qd = (q - previous_q_) / dt;
  if (!have_previous_q_)
    velocity_ = PoseRate::Zero();
  else if (three)
    velocity_ = three_drive_pose_rate(*jm, failed_, qd).value_or(velocity_);
  else
    velocity_ = pose_rate(*jm, qd);
  out.measured_velocity = velocity_;
  previous_q_ = q;
  have_previous_q_ = true;
  pose_ = *x;

  // Cartesian PD on e = x_d − x, plus the model's wrench for the desired motion.
  out.error = setpoint.pose - *x;
  const PoseRate error_rate = setpoint.velocity - velocity_;
  out.wrench = as_vector(settings_.kp).cwiseProduct(out.error) +
               as_vector(settings_.kd).cwiseProduct(error_rate);
  DriveForces friction_ff = DriveForces::Zero();
  if (settings_.feedforward) {
    if (const auto w =
            inverse_dynamics(machine_, setpoint.pose, setpoint.velocity, setpoint.acceleration))
      out.wrench += *w;
    // The drives' friction at their desired velocities: the distribution optimises the sum.
    const auto j_desired = jacobian(g, setpoint.pose);
    friction_ff = friction(machine_.inertia,
                           DriveVelocities((j_desired ? *j_desired : *jm) * setpoint.velocity));
  }

  out.friction = friction_ff;
  if (three) {
    // Not redundant any more: the one solution with the failed drive at zero.
    Distribution& d = out.distribution;
    const auto forces = three_drive_forces(*jm, failed_, out.wrench, friction_ff);
    d.singular = !forces;
    d.forces = forces.value_or(DriveForces::Zero());
    d.internal = null_vector(*jm).dot(d.forces - friction_ff);
    d.peak = d.forces.cwiseAbs().maxCoeff();
    d.exceeds_limit = d.wrench_infeasible = d.peak > machine_.limits.drive_force || d.singular;
  } else {
    distribute(*x, *jm, out, dt);
  }

  // The force limit: scaled as a whole, the wrench keeps its direction.
  out.forces = out.distribution.forces;
  const double peak = out.forces.cwiseAbs().maxCoeff();
  if (peak > machine_.limits.drive_force) {
    out.forces *= machine_.limits.drive_force / peak;
    out.saturated = true;
  }
  return out;
}

}  // namespace archi
