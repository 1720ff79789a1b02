#include "archi/trajectory/jog.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace archi {

Jog::Jog(const JogLimits& limits) : limits_(limits) {
  const bool ok = limits.max_velocity.allFinite() && limits.max_acceleration.allFinite() &&
                  (limits.max_velocity.array() > 0.0).all() &&
                  (limits.max_acceleration.array() > 0.0).all();
  if (!ok)
    throw std::invalid_argument(
        "jog limits must be positive and finite on x, y and θ (velocity and acceleration)");
}

void Jog::reset(const Pose& pose) {
  setpoint_ = Setpoint{pose, PoseRate::Zero(), PoseRate::Zero()};
  target_.setZero();
}

bool Jog::command(const PoseRate& velocity) {
  if (!velocity.allFinite()) return false;
  target_ = velocity.cwiseMax(-limits_.max_velocity).cwiseMin(limits_.max_velocity);
  return true;
}

void Jog::stop() { target_.setZero(); }

const Setpoint& Jog::step(double dt) {
  if (!(dt > 0.0)) return setpoint_;
  for (int axis = 0; axis < kDof; ++axis) {
    const double amax = limits_.max_acceleration(axis);
    const double v = setpoint_.velocity(axis);
    // The acceleration that reaches the command within this step, or the limit.
    const double a = std::clamp((target_(axis) - v) / dt, -amax, amax);
    const double v_next = v + a * dt;
    setpoint_.pose(axis) += 0.5 * (v + v_next) * dt;
    setpoint_.velocity(axis) = v_next;
    setpoint_.acceleration(axis) = a;
  }
  return setpoint_;
}

bool Jog::at_rest() const { return target_.isZero(0.0) && setpoint_.velocity.isZero(0.0); }

Pose Jog::stopping_pose() const {
  const PoseRate& v = setpoint_.velocity;
  return setpoint_.pose +
         PoseRate(v.cwiseProduct(v.cwiseAbs()).cwiseQuotient(2.0 * limits_.max_acceleration));
}

}  // namespace archi
