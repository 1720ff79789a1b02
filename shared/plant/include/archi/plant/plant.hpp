#pragma once
// The simulated machine: rigid-body dynamics (model/dynamics.hpp) on the TRUE geometry — the
// nominal one plus the imperfections of PlantSettings that the controller does not know — with
// the amplifiers' force loops, drive friction and encoder resolution. With
// `[plant] arm_stiffness_N_per_m` > 0 it is the compliant plant instead
// (model/compliant_dynamics.hpp): each carriage its own body, each arm a spring-damper. Either
// may add encoder noise and a cogging force ripple.
#include <array>
#include <cstdint>

#include "archi/config/machine_config.hpp"
#include "archi/model/compliant_dynamics.hpp"
#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"
#include "archi/plant/gaussian_noise.hpp"

namespace archi {

/// Fault bits of the plant (DriveReadout::faults).
enum class PlantFault : std::uint32_t {
  none = 0,
  /// The pose left the reach of an arm (stretched straight): the simulation cannot go on and
  /// holds the last pose at rest; real hardware would have broken something.
  out_of_reach = 1u << 0,
  /// A drive is beyond its stroke. No end stop is modelled: the plant moves on.
  stroke = 1u << 1,
};

class Plant {
 public:
  /// At rest at `start`, amplifiers enabled with zero force. `config.machine` is the nominal
  /// machine, `config.plant` its imperfections and the integration settings,
  /// `config.control.period` the tick the substeps divide. Throws std::invalid_argument if the
  /// true geometry cannot reach `start`, or if the substeps are too few for the arms' springs
  /// (plant_step.hpp). The compliant plant starts with its springs at rest length.
  Plant(const MachineConfig& config, const Pose& start);

  /// Sets the amplifiers' force command (N), held until the next call. Each amplifier clamps
  /// its command to the drive force limit, then follows it with a first-order lag. Real-time.
  void command(const DriveForces& forces);
  /// Disabled, the amplifiers' command is zero whatever is written (their lag still applies).
  /// Real-time.
  void set_enabled(bool enabled) { enabled_ = enabled; }
  bool enabled() const { return enabled_; }

  /// Integrates `duration` seconds: settings().substeps equal steps per control period (more
  /// for a longer duration). Real-time.
  void advance(double duration);

  double time() const { return time_; }
  const Pose& pose() const { return x_; }
  const PoseRate& velocity() const { return xd_; }
  /// ẍ at the end of the last advance().
  const PoseRate& acceleration() const { return xdd_; }
  /// The forces the amplifiers produce now (N).
  const DriveForces& drive_forces() const { return force_; }
  /// True carriage positions (m) and their speeds: q(x) on the true geometry for the rigid
  /// plant, the carriages' own for the compliant one.
  DrivePositions drive_positions() const;
  DriveVelocities drive_velocities() const;
  /// What the encoders read: true carriage position minus the encoder zero error, plus this
  /// tick's noise, in whole counts.
  DrivePositions encoder_positions() const;
  /// OR of PlantFault bits.
  std::uint32_t faults() const { return faults_; }

  bool compliant() const { return compliant_; }
  /// The compliant plant's arms now (zero on the rigid plant).
  ArmForces arm_forces() const;

  /// Energy counters since construction (J), for energy-balance checks: drive_work() =
  /// ΔKE + ΔPE + Δspring_energy() + friction_loss() + damper_loss() up to the integration
  /// error. Drive work is the amplifiers' (the cogging force is in the potential energy).
  double drive_work() const { return work_; }
  double friction_loss() const { return loss_; }
  double damper_loss() const { return damper_loss_; }
  double kinetic_energy() const;
  /// m_n g y (0 without gravity) plus the cogging potential Σ A p/(2π) (1 − cos(2π c_i/p)).
  double potential_energy() const;
  double spring_energy() const;  ///< Σ ½ k ε_i², 0 on the rigid plant

  /// The machine the plant really is (true geometry, the nominal inertias and limits).
  const Machine& machine() const { return machine_; }
  const PlantSettings& settings() const { return settings_; }

 private:
  /// The amplifiers' force at the start, the middle and the end of an integration step.
  using StepForces = std::array<DriveForces, 3>;
  // State integrated by RK4: pose, velocity, and the two energy counters.
  struct State {
    Pose x;
    PoseRate xd;
    double work, loss;
  };
  struct Rate {
    PoseRate xd, xdd;
    double power, loss;
    bool ok;
  };
  Rate derivative(const State& s, const DriveForces& force) const;
  DriveForces amplifier_force(double t) const;
  void step(double h, const StepForces& force);

  // The compliant plant's RK4 state: nacelle, carriages and three energy counters.
  struct CompliantStep {
    CompliantState s;
    double work, loss, damper;
  };
  struct CompliantRate {
    CompliantState d;  // (ẋ, ẍ, ċ, c̈)
    double power, loss, damper;
  };
  CompliantRate derivative(const CompliantStep& s, const DriveForces& force) const;
  void compliant_step(double h, const StepForces& force);

  DriveForces cogging(const DrivePositions& c) const;

  Machine machine_;
  PlantSettings settings_;
  double gravity_;
  double max_step_;  // the control period over the substeps
  bool enabled_ = true;
  Pose x_;
  PoseRate xd_ = PoseRate::Zero();
  PoseRate xdd_ = PoseRate::Zero();
  DriveForces force_ = DriveForces::Zero();   // amplifier output
  DriveForces target_ = DriveForces::Zero();  // clamped command
  double time_ = 0.0;
  double work_ = 0.0, loss_ = 0.0;
  std::uint32_t faults_ = 0;

  bool compliant_;
  ArmSpring spring_;
  DrivePositions c_ = DrivePositions::Zero();  // compliant: carriage positions and speeds
  DriveVelocities cd_ = DriveVelocities::Zero();
  double damper_loss_ = 0.0;
  GaussianNoise noise_source_;
  DriveVector noise_ = DriveVector::Zero();  // this tick's encoder noise (m)
};

}  // namespace archi
