// The simulated plant against independent references: energy balance, rest, the null space of
// J_mᵀ, the inverse model, the amplifier's first-order lag.
#include <gtest/gtest.h>

#include <cmath>

#include "archi/distribution/force_distribution.hpp"
#include "archi/model/dynamics.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/model/kinematics.hpp"
#include "archi/motion/simulation.hpp"
#include "archi/plant/plant.hpp"
#include "archi/plant/simulated_drives.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "archi/trajectory/path.hpp"

namespace archi {
namespace {

const Pose kCentre(1.15, -0.55, 0.3);
const Pose kPaperFrom = kPaperMoveStart;
const Pose kPaperTo = kPaperMoveEnd;

// The largest |W_drives − ΔKE − ΔPE − friction losses| over the paper's move and its settle,
// in closed loop, checked after every tick.
double worst_energy_residual(const MachineConfig& cfg, double* peak_kinetic = nullptr) {
  const Segment move = line_segment(kPaperFrom, kPaperTo, 0.4);
  MotionSimulation sim(cfg, std::span<const Segment>(&move, 1), 0.1);
  const Plant& p = sim.drives().plant();
  const double e0 = p.kinetic_energy() + p.potential_energy();
  double worst = 0.0, peak = 0.0;
  while (!sim.done()) {
    sim.tick();
    const double stored = p.kinetic_energy() + p.potential_energy() - e0;
    worst = std::max(worst, std::abs(p.drive_work() - stored - p.friction_loss()));
    peak = std::max(peak, p.kinetic_energy());
  }
  if (peak_kinetic) *peak_kinetic = peak;
  EXPECT_GT(p.friction_loss(), 5.0);  // the drives put ~14 J in; friction takes it all back
  return worst;
}

TEST(Plant, DriveWorkEqualsStoredEnergyPlusFrictionLossesAtEveryTick) {
  for (bool gravity : {false, true}) {
    MachineConfig cfg;
    cfg.plant.gravity = gravity;
    double peak_kinetic = 0.0;
    const double worst = worst_energy_residual(cfg, &peak_kinetic);
    EXPECT_GT(peak_kinetic, 10.0);
    // RK4 at the default 50 µs step balances to ~4e-11 J of ~14 J; an error in the mass
    // matrix or in J̇_m would break the balance by joules.
    EXPECT_LT(worst, 1e-9) << "gravity " << gravity;
  }
}

TEST(Plant, EnergyErrorIsFourthOrderInTheStep) {
  // Halving the step divides the residual by about 2⁴ = 16: RK4, and nothing else wrong.
  MachineConfig coarse, fine;
  coarse.plant.substeps = 5;
  fine.plant.substeps = 10;
  const double ratio = worst_energy_residual(coarse) / worst_energy_residual(fine);
  EXPECT_GT(ratio, 10.0);
  EXPECT_LT(ratio, 40.0);
}

TEST(Plant, BodyAtRestStaysAtRest) {
  MachineConfig cfg;
  Plant p(cfg, kCentre);
  for (int i = 0; i < 2000; ++i) p.advance(cfg.control.period);
  EXPECT_EQ(p.pose(), kCentre);
  EXPECT_EQ(p.kinetic_energy(), 0.0);
  EXPECT_NEAR(p.time(), 1.0, 1e-9);
}

TEST(Plant, GravityIsHeldByItsStaticForces) {
  MachineConfig cfg;
  cfg.plant.gravity = true;
  Plant p(cfg, kCentre);
  const Jacobian jm = *jacobian(p.machine().geometry, kCentre);
  const Wrench weight(0.0, cfg.machine.inertia.nacelle_mass * kStandardGravity, 0.0);
  p.command(ForceDistribution::min_euclidean(jm, weight));
  p.advance(0.01);  // the amplifiers come up to force; the nacelle sags a little meanwhile
  const Pose sagged = p.pose();
  EXPECT_LT(sagged.y(), kCentre.y());
  EXPECT_GT(sagged.y(), kCentre.y() - 1e-4);
  // Without the force it would fall 5 mm in 10 ms more; held, it stays within its own sag.
  p.advance(0.01);
  EXPECT_NEAR(p.pose().y(), sagged.y(), 2e-5);
}

TEST(Plant, InternalForceProducesNoMotion) {
  MachineConfig cfg;
  Plant p(cfg, kCentre);
  const Jacobian jm = *jacobian(p.machine().geometry, kCentre);
  const DriveVector k = null_vector(jm);
  p.command(400.0 * k);  // hundreds of newtons, all against each other
  for (int i = 0; i < 1000; ++i) p.advance(cfg.control.period);
  EXPECT_GT(p.drive_forces().cwiseAbs().maxCoeff(), 100.0);
  EXPECT_LT((p.pose() - kCentre).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Plant, InternalForceDoesNotChangeAMotion) {
  // The same drive forces with and without 300 N·k(x) added, k recomputed at each hold from
  // the current pose: the same motion, up to the force held while the pose (and k) moves on,
  // which vanishes linearly with the hold time. No amplifier lag, so that the added force is
  // exactly λ·k when applied.
  MachineConfig cfg;
  cfg.plant.amplifier_time_constant = 0.0;
  double previous = 0.0;
  for (double hold : {5e-4, 5e-5, 5e-6}) {
    Plant a(cfg, kCentre), b(cfg, kCentre);
    const int holds = static_cast<int>(std::lround(0.2 / hold));
    for (int i = 0; i < holds; ++i) {
      const double t = i * hold;
      const DriveForces f(60.0 * std::sin(20 * t), 40.0 * std::cos(15 * t),
                          -50.0 * std::sin(10 * t), 30.0);
      a.command(f);
      b.command(f + 300.0 * null_vector(*jacobian(b.machine().geometry, b.pose())));
      a.advance(hold);
      b.advance(hold);
    }
    ASSERT_GT((a.pose() - kCentre).norm(), 0.5);  // it moved (θ turned over a radian)
    const double difference = (a.pose() - b.pose()).cwiseAbs().maxCoeff();
    if (previous > 0.0) {
      EXPECT_LT(difference, previous / 8.0) << "hold " << hold;
    }
    previous = difference;
  }
  EXPECT_LT(previous, 2e-4);  // 5 µs holds: 0.01°, against 300 N of internal force
}

TEST(Plant, EncodersReadTheInverseModelOfTheTruePose) {
  MachineConfig cfg;
  cfg.plant.arm_length_error = {0.001, -0.0005, 0.0, 0.0008};
  cfg.plant.drive_offset = {0.0002, 0.0, -0.0003, 0.0001};
  const Segment move = line_segment(kPaperFrom, kPaperTo, 0.4);
  MotionSimulation sim(cfg, std::span<const Segment>(&move, 1), 0.0);
  Geometry truth = cfg.machine.geometry;
  for (int i = 0; i < kDrives; ++i) {
    truth.arm_length[i] += cfg.plant.arm_length_error[i];
    truth.drive_offset[i] = cfg.plant.drive_offset[i];
  }
  const double res = cfg.plant.encoder_resolution;
  while (!sim.done()) {
    const TickSample& s = sim.tick();
    const DrivePositions expected = *inverse_kinematics(truth, s.actual);
    const DriveVector below = expected - s.encoders;  // counts truncate
    EXPECT_GE(below.minCoeff(), -1e-12) << s.time;
    EXPECT_LT(below.maxCoeff(), res * (1 + 1e-6)) << s.time;
    const DriveVector counts = s.encoders / res;
    EXPECT_LT((counts - counts.array().round().matrix()).cwiseAbs().maxCoeff(), 1e-6);
  }
  // The controller's nominal model sees the imperfection as a pose error of about a millimetre.
  const Plant& p = sim.drives().plant();
  const Pose seen = *forward_kinematics(cfg.machine.geometry, p.encoder_positions(), p.pose());
  EXPECT_GT((seen - p.pose()).head<2>().norm(), 1e-5);
  EXPECT_LT((seen - p.pose()).head<2>().norm(), 3e-3);
}

TEST(Plant, AmplifierIsAFirstOrderLagSaturatedAtTheLimit) {
  MachineConfig cfg;
  const double tau = cfg.plant.amplifier_time_constant;
  Plant p(cfg, kCentre);
  const Jacobian jm = *jacobian(p.machine().geometry, kCentre);
  const DriveVector k = null_vector(jm);  // internal: nothing moves, only the force loop acts
  p.command(200.0 * k);
  p.advance(tau);
  EXPECT_LT((p.drive_forces() - 200.0 * (1 - std::exp(-1.0)) * k).cwiseAbs().maxCoeff(), 1e-9);
  p.command(10000.0 * k);  // far above the limit: each amplifier clamps its own command
  p.advance(50 * tau);
  for (int i = 0; i < kDrives; ++i)
    EXPECT_NEAR(std::abs(p.drive_forces()(i)), cfg.machine.limits.drive_force, 1e-6) << i;
}

TEST(Plant, DisabledAmplifiersProduceNoForce) {
  MachineConfig cfg;
  SimulatedDrives drives(cfg, kCentre);
  drives.set_enabled(false);
  for (int i = 0; i < 200; ++i) drives.write(DriveForces(300, -200, 100, 50));
  EXPECT_EQ(drives.plant().drive_forces(), DriveForces::Zero());
  EXPECT_EQ(drives.plant().pose(), kCentre);
  drives.set_enabled(true);
  drives.write(DriveForces(300, -200, 100, 50));
  EXPECT_GT(drives.plant().drive_forces().cwiseAbs().maxCoeff(), 100.0);
}

TEST(Plant, ReadoutIsTheQuantisedEncoders) {
  MachineConfig cfg;
  SimulatedDrives drives(cfg, kCentre);
  const DriveReadout r = drives.read();
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_EQ(r.position, drives.plant().encoder_positions());
  EXPECT_STREQ(drives.name(), "simulated plant");
}

TEST(Plant, RefusesAStartOutOfReach) {
  MachineConfig cfg;
  EXPECT_THROW(Plant(cfg, Pose(1.15, -0.95, 0.0)), std::invalid_argument);
}

TEST(Plant, PullingAnArmPastVerticalFaultsAndHolds) {
  MachineConfig cfg;
  SimulatedDrives drives(cfg, Pose(1.15, -0.80, 0.0));
  // Drives 1 and 2 pushed together at full force: sub-robot A's arms stand up straight.
  const auto out_of_reach = static_cast<std::uint32_t>(PlantFault::out_of_reach);
  for (int i = 0; i < 2000 && !(drives.read().faults & out_of_reach); ++i)
    drives.write(DriveForces(750, -750, 0, 0));
  const DriveReadout r = drives.read();
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.faults & out_of_reach);
  const Pose held = drives.plant().pose();
  EXPECT_TRUE(held.allFinite());
  drives.write(DriveForces(-750, 750, 0, 0));
  EXPECT_EQ(drives.plant().pose(), held);
}

}  // namespace
}  // namespace archi
