#pragma once
// Jogging: the operator holds a velocity per axis; the setpoint follows it within acceleration
// limits, and stops at the limit when told (or when the core's lease on the jog runs out).
#include "archi/trajectory/segment.hpp"

namespace archi {

struct JogLimits {
  PoseRate max_velocity{0.25, 0.25, 3.141592653589793};     ///< m/s, m/s, rad/s (180°/s)
  PoseRate max_acceleration{2.0, 2.0, 12.566370614359172};  ///< m/s², m/s², rad/s² (720°/s²)
};

/// A velocity-commanded setpoint. Each axis ramps its velocity towards its command at its
/// acceleration limit (a trapezoid per axis); the pose is integrated exactly for that
/// piecewise-constant acceleration.
class Jog {
 public:
  /// Throws std::invalid_argument unless every limit is positive and finite.
  explicit Jog(const JogLimits& limits = JogLimits{});

  /// At rest at `pose` (the current setpoint), with no command. Real-time.
  void reset(const Pose& pose);

  /// New velocity to reach, each axis clamped to its limit. A non-finite command is refused
  /// (returns false) and changes nothing. Real-time.
  bool command(const PoseRate& velocity);

  /// Velocity command zero: every axis decelerates at its limit. Real-time.
  void stop();

  /// Advances the setpoint by `dt` seconds and returns it. Real-time.
  const Setpoint& step(double dt);

  const Setpoint& setpoint() const { return setpoint_; }
  const PoseRate& commanded() const { return target_; }
  /// Stopped and told to stay stopped.
  bool at_rest() const;

  /// Where the setpoint would come to rest if stop() were called now: what the core checks
  /// against the workspace before it lets a jog go on. Real-time.
  Pose stopping_pose() const;

  const JogLimits& limits() const { return limits_; }

 private:
  JogLimits limits_;
  Setpoint setpoint_;
  PoseRate target_ = PoseRate::Zero();
};

}  // namespace archi
