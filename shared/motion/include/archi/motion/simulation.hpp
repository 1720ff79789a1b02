#pragma once
// A motion run against the simulated plant the way the real-time core runs it, tick by tick:
// read the encoders → setpoint → CartesianController → write the drive forces (the plant
// advances one period). For archi-sim, the tests, the benchmarks and the console's strategy
// comparison.
#include <cstdint>
#include <span>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/control/cartesian_controller.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/plant/simulated_drives.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi {

/// One control tick, everything at its start time.
struct TickSample {
  double time = 0.0;  ///< s from the start of the motion
  Setpoint desired;
  bool pose_valid = false;
  Pose measured = Pose::Zero();  ///< the controller's forward model
  PoseRate measured_velocity = PoseRate::Zero();
  Pose error = Pose::Zero();   ///< x_d − x as the controller sees it
  Pose actual = Pose::Zero();  ///< the plant's true pose, velocity and acceleration
  PoseRate actual_velocity = PoseRate::Zero();
  PoseRate actual_acceleration = PoseRate::Zero();
  DrivePositions encoders = DrivePositions::Zero();
  DriveVelocities drive_velocities = DriveVelocities::Zero();  ///< true q̇
  DriveForces distributed = DriveForces::Zero();  ///< the wrench's distribution, before friction
                                                  ///< feed-forward and limit
  DriveForces command = DriveForces::Zero();      ///< written to the drives
  DriveForces applied = DriveForces::Zero();      ///< what the amplifiers produce
  double internal = 0.0;  ///< λ: the null-space component of the distribution (N)
  /// J_mᵀ λk on the plant's true geometry at its true pose, k the controller's null vector:
  /// the part of the commanded internal force that reaches the nacelle because the
  /// controller's k is not the robot's (zero on a perfect robot).
  Wrench internal_wrench = Wrench::Zero();
  Strategy strategy = Strategy::min_infinity;
  bool saturated = false;
};

/// Largest values over a run (move and settle).
struct SimulationPeaks {
  double max_drive_force = 0.0;                 ///< N: max |F_i| written to the drives
  double max_distributed_force = 0.0;           ///< N: the same for the distribution alone
  double max_force_step = 0.0;                  ///< N: max |F_i(k) − F_i(k−1)| written
  double max_internal = 0.0;                    ///< N: max |λ|
  Wrench max_internal_wrench = Wrench::Zero();  ///< per axis max |TickSample::internal_wrench|
  Pose max_error = Pose::Zero();           ///< |x_d − x| per axis (m, m, rad), controller's view
  Pose max_true_error = Pose::Zero();      ///< |x_d − x| per axis, the plant's true pose
  double peak_drive_speed = 0.0;           ///< m/s
  double peak_nacelle_speed = 0.0;         ///< m/s: |(ẋ, ẏ)| of C
  double peak_angular_speed = 0.0;         ///< rad/s
  double peak_nacelle_acceleration = 0.0;  ///< m/s²: |(ẍ, ÿ)| of C
  int saturated_ticks = 0;
  int invalid_pose_ticks = 0;
};

/// A motion being run. Starts at rest at the first segment's start, strategy and preload from
/// the configuration; no plan check (simulate() does it). Between ticks a caller may change the
/// controller (strategy, gains) as an operator would.
class MotionSimulation {
 public:
  /// `settle_time`: seconds held at the final setpoint after the motion. Throws
  /// std::invalid_argument on an empty motion or a start the plant cannot be at.
  MotionSimulation(const MachineConfig& config, std::span<const Segment> motion,
                   double settle_time);

  bool done() const { return tick_ > last_tick_; }
  /// Runs one tick and returns its sample (valid until the next tick). Allocates nothing.
  const TickSample& tick();

  double time() const;
  double motion_duration() const { return duration_; }
  /// The setpoint of the motion at `t` (at rest at the ends).
  Setpoint setpoint(double t) const;

  CartesianController& controller() { return controller_; }
  const SimulatedDrives& drives() const { return drives_; }
  const SimulationPeaks& peaks() const { return peaks_; }

 private:
  MachineConfig config_;
  std::vector<Segment> motion_;
  double duration_ = 0.0;
  CartesianController controller_;
  SimulatedDrives drives_;
  long tick_ = 0;
  long last_tick_ = 0;
  TickSample sample_;
  DriveForces last_command_ = DriveForces::Zero();
  SimulationPeaks peaks_;
};

struct SimulationOptions {
  double settle_time = 0.1;  ///< s at the final setpoint after the motion
  bool record = true;        ///< keep every tick's sample
};

struct SimulationResult {
  PlanVerdict plan;  ///< refused: nothing was run
  SimulationPeaks peaks;
  std::uint32_t plant_faults = 0;  ///< PlantFault bits seen during the run
  std::vector<TickSample> samples;
  bool ran() const { return plan.ok; }
};

/// Plan check, then the whole motion and its settle under `config` (its control strategy and
/// preload). Throws std::invalid_argument on an empty motion.
SimulationResult simulate(const MachineConfig& config, std::span<const Segment> motion,
                          const SimulationOptions& options = {});

SimulationResult simulate(const MachineConfig& config, const Segment& segment,
                          const SimulationOptions& options = {});

}  // namespace archi
