#include "supervisor.hpp"

#include <algorithm>
#include <cmath>

#include "archi/model/workspace.hpp"
#include "command_check.hpp"

namespace archi {

namespace {

constexpr double kRestFilterTime = 0.01;  ///< s: low-pass of the nacelle speed for "at rest"

}  // namespace

Supervisor::Supervisor(const MachineConfig& config, const CoreSettings& settings)
    : config_(config), settings_(settings) {}

void Supervisor::observe(const DrivePositions& q, const ControlStep& step, double dt) {
  // Drive speeds from the encoders over four ticks (≈ 0.5 mm/s of quantisation noise).
  for (std::size_t i = q_history_.size() - 1; i > 0; --i) {
    q_history_[i] = q_history_[i - 1];
    dt_history_[i] = dt_history_[i - 1];
  }
  q_history_[0] = q;
  dt_history_[0] = dt;
  q_count_ = std::min<int>(q_count_ + 1, static_cast<int>(q_history_.size()));

  const double alpha = dt / (kRestFilterTime + dt);
  const PoseRate v = step.pose_valid ? step.measured_velocity : PoseRate::Zero();
  rest_filter_speed_ += alpha * (std::hypot(v.x(), v.y()) - rest_filter_speed_);
  rest_filter_angular_ += alpha * (std::abs(v.z()) - rest_filter_angular_);
}

FaultCode Supervisor::check(const DriveReadout& in, const ControlStep& step, int degraded_drive,
                            MessageText& why) const {
  const ControlSettings& c = config_.control;
  // The core has cut the drives for any drive fault but the degraded stop's own.
  if (!in.ok && !(degraded_drive >= 0 && in.failed_drives == (1u << degraded_drive))) {
    why << "drive backend fault (bits " << in.faults << "): drives cut";
    return FaultCode::drive_fault;
  }
  if (!step.pose_valid) {
    why << "the forward model found no pose for the encoder readings: drives cut";
    return FaultCode::pose_lost;
  }
  if (const WorkspaceCheck w = check_workspace(config_.machine, step.measured);
      w.has(WorkspaceViolation::stroke) || w.has(WorkspaceViolation::unreachable)) {
    why << "the nacelle left the workspace (";
    describe_violation(w, why);
    why << "): drives cut";
    return FaultCode::workspace;
  }
  if (std::abs(step.error.x()) > c.following_error ||
      std::abs(step.error.y()) > c.following_error ||
      std::abs(step.error.z()) > c.following_error_theta) {
    why << "following error (";
    why.fixed(step.error.x() * 1000.0, 2) << " mm, ";
    why.fixed(step.error.y() * 1000.0, 2) << " mm, ";
    why.fixed(degrees(step.error.z()), 2) << " deg) above (";
    why.fixed(c.following_error * 1000.0, 1) << " mm, ";
    why.fixed(degrees(c.following_error_theta), 1) << " deg): drives cut";
    return FaultCode::following_error;
  }
  if (q_count_ < static_cast<int>(q_history_.size())) return FaultCode::none;
  const double window = dt_history_[0] + dt_history_[1] + dt_history_[2] + dt_history_[3];
  for (int i = 0; i < kDrives; ++i) {
    if (i == degraded_drive) continue;  // its encoder may be the one lost
    const double speed = std::abs(q_history_[0][i] - q_history_[4][i]) / window;
    if (speed > config_.machine.limits.drive_speed) {
      why << "drive " << (i + 1) << " at ";
      why.fixed(speed, 2) << " m/s, above its limit of ";
      why.fixed(config_.machine.limits.drive_speed, 2) << " m/s: drives cut";
      return FaultCode::drive_overspeed;
    }
  }
  return FaultCode::none;
}

FaultCode Supervisor::check_gap(double gap, MessageText& why) const {
  if (gap <= settings_.stall_limit) return FaultCode::none;
  why << "loop stalled: ";
  why.fixed(gap * 1e3, 1) << " ms between two ticks (limit ";
  why.fixed(settings_.stall_limit * 1e3, 1)
      << " ms) with the drives on; controlled stop, then drives off";
  return FaultCode::loop_stalled;
}

bool Supervisor::at_rest() const {
  return rest_filter_speed_ < settings_.rest_speed &&
         rest_filter_angular_ < settings_.rest_angular_speed;
}

}  // namespace archi
