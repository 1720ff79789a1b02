#include "jog_motion.hpp"

#include "archi/model/workspace.hpp"

namespace archi {

JogMotion::JogMotion(const JogLimits& limits, const Machine& machine, const Pose& margin)
    : machine_(machine), margin_(margin), jog_(limits) {}

void JogMotion::start(const Pose& from) {
  jog_.reset(from);
  at_boundary_ = false;
}

void JogMotion::command(const PoseRate& v, double lease_end) {
  if (v.isZero(0.0)) {
    jog_.stop();
  } else {
    if (jog_.commanded() != v) at_boundary_ = false;
    jog_.command(v);
  }
  lease_end_ = lease_end;
}

Setpoint JogMotion::advance(double dt, double now, bool& reached_boundary) {
  reached_boundary = false;
  if (now >= lease_end_) jog_.stop();
  // Keep the pose where the jog would come to rest inside the workspace: if one more step
  // would put it outside, stop now (the current one was checked on the previous tick).
  Jog probe = jog_;
  probe.step(dt);
  const Pose ahead =
      probe.stopping_pose() + Pose(probe.setpoint().velocity.array().sign() * margin_.array());
  if (!probe.commanded().isZero(0.0) && !check_workspace(machine_, ahead).ok()) {
    jog_.stop();
    reached_boundary = !at_boundary_;
    at_boundary_ = true;
  }
  return jog_.step(dt);
}

}  // namespace archi
