#pragma once
// The control law of one 500 µs tick (paper IV.1, Figure 7): forward model → Cartesian PD
// (with optional model feed-forward) → force distribution → drive force limit.
#include "archi/control/control_settings.hpp"
#include "archi/distribution/force_distribution.hpp"
#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi {

/// Everything one tick computed, for the drives and for telemetry.
struct ControlStep {
  bool pose_valid = false;     ///< false: the forward model found no pose (forces are zero)
  Pose measured = Pose::Zero();              ///< from the forward model
  PoseRate measured_velocity = PoseRate::Zero();
  Pose error = Pose::Zero();                 ///< x_d − x
  Wrench wrench = Wrench::Zero();            ///< F_nac the PD and feed-forward ask for
  Distribution distribution;                 ///< before the limit
  DriveForces forces = DriveForces::Zero();  ///< what to write to the drives, within the limit
  bool saturated = false;                    ///< forces were scaled down to the limit
};

class CartesianController {
 public:
  CartesianController(const Machine& machine, const ControlSettings& settings);

  /// Starts estimating from a known pose (after power-up or a reset); forgets the
  /// velocity estimate and any strategy blend.
  void reset(const Pose& pose);

  /// One tick. `q`: encoders; `setpoint`: from the trajectory or the jog; `dt`: the measured
  /// period (s). Real-time: no allocation, no lock, no system call.
  ControlStep step(const DrivePositions& q, const Setpoint& setpoint, double dt);

  /// Switches strategy (and preload) without a step in drive forces: both solutions satisfy
  /// J_mᵀ F_d = F_nac, so their blend over `strategy_blend_time` does too. Real-time.
  void select_strategy(Strategy strategy, double preload);
  Strategy strategy() const;
  double preload() const;

  /// Replaces the gains (validated by the caller). Real-time.
  void set_gains(const std::array<double, 3>& kp, const std::array<double, 3>& kd);

  const Machine& machine() const { return machine_; }
  const ControlSettings& settings() const { return settings_; }

 private:
  Machine machine_;
  ControlSettings settings_;
  // The implementation adds its per-tick state here (previous pose, blend, distributions).
};

}  // namespace archi
