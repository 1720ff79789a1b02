#pragma once
// The control law of one 500 µs tick (paper IV.1, Figure 7): forward model → Cartesian PD
// (with optional model feed-forward) → force distribution → drive force limit.
#include "archi/config/control_settings.hpp"
#include "archi/distribution/force_distribution.hpp"
#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi {

/// Everything one tick computed, for the drives and for telemetry.
struct ControlStep {
  bool pose_valid = false;       ///< false: the forward model found no pose (forces are zero)
  Pose measured = Pose::Zero();  ///< from the forward model
  PoseRate measured_velocity = PoseRate::Zero();
  Pose error = Pose::Zero();                   ///< x_d − x
  Wrench wrench = Wrench::Zero();              ///< F_nac the PD and feed-forward ask for
  DriveForces friction = DriveForces::Zero();  ///< the friction feed-forward in it
  Distribution distribution;                   ///< friction included, before the limit
  DriveForces forces = DriveForces::Zero();    ///< what to write to the drives, within the limit
  bool saturated = false;                      ///< forces were scaled down to the limit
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
  /// Selecting again during a blend: back to the strategy being left runs the blend backwards
  /// from where it is; any other choice starts when the blend ends. A non-finite preload is
  /// ignored.
  void select_strategy(Strategy strategy, double preload);
  /// The last selected strategy and preload (in effect once any blend ends).
  Strategy strategy() const;
  double preload() const;

  /// From the next step on, without drive `failed` (0..3): the pose from the three other
  /// encoders (the 3-of-4 forward model, seeded by the last pose), its rate from theirs, and
  /// the forces by the unique three-drive statics with drive `failed` at zero
  /// (model/three_drive_statics.hpp); the strategy plays no part. −1: all four again. The
  /// degraded stop of docs/design.md. Real-time.
  void use_three_drives(int failed);
  /// The drive left out, −1 when all four are used.
  int failed_drive() const { return failed_; }

  /// Replaces the gains (validated by the caller). Real-time.
  void set_gains(const std::array<double, 3>& kp, const std::array<double, 3>& kd);

  const Machine& machine() const { return machine_; }
  const ControlSettings& settings() const { return settings_; }

 private:
  // A strategy with its preload: what select_strategy() chooses.
  struct Choice {
    Strategy strategy;
    double preload;
    bool operator==(const Choice& other) const;
  };
  void start_blend(const Choice& next);
  /// out.distribution of out.wrench and out.friction at `x` under the strategy, with its blend.
  void distribute(const Pose& x, const Jacobian& jm, ControlStep& out, double dt);

  Machine machine_;
  ControlSettings settings_;
  // Forward model and velocity estimate.
  Pose pose_ = Pose::Zero();  // last measured pose: the forward model's seed
  int failed_ = -1;           // the drive left out (use_three_drives), −1: none
  DrivePositions previous_q_ = DrivePositions::Zero();
  bool have_previous_q_ = false;
  PoseRate velocity_ = PoseRate::Zero();
  // Force distribution: `active_` computes the selected strategy; during a blend `previous_`
  // still computes the one being left, each keeping its own λ history.
  ForceDistribution active_;
  ForceDistribution previous_;
  Choice choice_;
  Choice previous_choice_;
  double blend_ = 1.0;    // progress of the current blend, 0..1; 1: none
  bool pending_ = false;  // a choice made during a blend, started when it ends
  Choice pending_choice_;
};

}  // namespace archi
