// The compliant plant (docs/model.md "The compliant plant") against independent references:
// the energy balance with springs and dampers, the static deflection T = k ε under a held
// force, the free response of the linearised 7-body system (modal superposition, the arm
// lengths differentiated numerically), the rigid plant as the stiff limit, the encoder noise's
// statistics, and the paper's move on resources/compliant-plant.toml against the quasi-static
// deflection the arms must take.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>

#include "archi/config/machine_config.hpp"
#include "archi/config/plant_step.hpp"
#include "archi/model/dynamics.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/model/kinematics.hpp"
#include "archi/motion/simulation.hpp"
#include "archi/plant/plant.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "archi/trajectory/path.hpp"

namespace archi {
namespace {

const Pose kCentre(1.15, -0.55, 0.3);

MachineConfig example_config() {
  return load_machine_config(std::filesystem::path(ARCHI_SOURCE_DIR) / "resources" /
                             "compliant-plant.toml");
}

Segment paper_move() { return paper_move_segment(); }

// The largest |W − ΔKE − ΔPE − Δspring − friction − damper| over the paper's move and its
// settle, closed loop, after every tick.
double worst_energy_residual(const MachineConfig& cfg) {
  const Segment move = paper_move();
  MotionSimulation sim(cfg, std::span<const Segment>(&move, 1), 0.1);
  const Plant& p = sim.drives().plant();
  EXPECT_TRUE(p.compliant());
  const double e0 = p.kinetic_energy() + p.potential_energy() + p.spring_energy();
  double worst = 0.0, peak_spring = 0.0;
  while (!sim.done()) {
    sim.tick();
    const double stored = p.kinetic_energy() + p.potential_energy() + p.spring_energy() - e0;
    worst =
        std::max(worst, std::abs(p.drive_work() - stored - p.friction_loss() - p.damper_loss()));
    peak_spring = std::max(peak_spring, p.spring_energy());
  }
  EXPECT_GT(peak_spring, 1e-3);      // the arms did store energy
  EXPECT_GT(p.damper_loss(), 1e-3);  // and their dampers took some
  EXPECT_GT(p.friction_loss(), 5.0);
  return worst;
}

TEST(CompliantPlant, DriveWorkIsStoredEnergyPlusSpringsPlusLossesAtEveryTick) {
  for (bool gravity : {false, true}) {
    MachineConfig cfg = example_config();
    cfg.plant.gravity = gravity;
    // ~14 J in; RK4 at 50 µs balances to ~1e-10 J. A wrong sign or factor in an arm's force,
    // the cogging force or the damper's loss would break it by millijoules or more.
    EXPECT_LT(worst_energy_residual(cfg), 1e-8) << "gravity " << gravity;
  }
}

TEST(CompliantPlant, EnergyErrorIsFourthOrderInTheStep) {
  MachineConfig coarse = example_config(), fine = example_config();
  coarse.plant.substeps = 5;
  fine.plant.substeps = 10;
  const double ratio = worst_energy_residual(coarse) / worst_energy_residual(fine);
  EXPECT_GT(ratio, 10.0);
  EXPECT_LT(ratio, 40.0);
}

TEST(CompliantPlant, AHeldForceStretchesEachArmByItsTensionOverK) {
  // A constant internal force λk: the nacelle feels no net wrench, the carriages come to rest
  // against their arms, and each arm's tension T_i balances its drive along the rail,
  // F_i − friction_i = −e_i,x T_i, so ε_i = T_i / k = −(F_i − friction_i) / (k e_i,x), e_i the
  // arm's direction from the carriage to its joint as the plant's state places them (the
  // friction is what the last creep leaves, a few per mille of F).
  MachineConfig cfg = example_config();
  cfg.plant.encoder_noise = 0.0;
  cfg.plant.force_ripple = 0.0;
  Plant p(cfg, kCentre);
  const DriveForces f = 30.0 * null_vector(*jacobian(p.machine().geometry, kCentre));
  p.command(f);
  for (int i = 0; i < 4000; ++i) p.advance(cfg.control.period);  // 2 s: the modes die out
  EXPECT_LT(p.drive_velocities().cwiseAbs().maxCoeff(), 1e-4);   // creeping at most 0.1 mm/s
  const ArmForces arms = p.arm_forces();
  const ArmJoints b = arm_joints(p.machine().geometry, p.pose());
  for (int i = 0; i < kDrives; ++i) {
    const Eigen::Vector2d arm = b.of_drive(i) - Eigen::Vector2d(p.drive_positions()(i), 0.0);
    const double held = f(i) - friction(cfg.machine.inertia, p.drive_velocities()(i));
    const double expected = -held * arm.norm() / (cfg.plant.arm_stiffness * arm.x());
    EXPECT_GT(std::abs(expected), 2e-4) << i;  // a soft arm: tenths of a millimetre
    EXPECT_NEAR(arms.elongation(i), expected, 1e-3 * std::abs(expected)) << i;
    // and to first order σ_i F_i / (k cos α_i) with cos α_i = s_i / L_i: within ε / L.
    const double l = p.machine().geometry.arm_length[i];
    const double cos_alpha = std::sqrt(l * l - b.of_drive(i).y() * b.of_drive(i).y()) / l;
    EXPECT_NEAR(arms.elongation(i), kDriveSide[i] * held / (cfg.plant.arm_stiffness * cos_alpha),
                std::abs(expected) * (2.0 * std::abs(expected) / l + 1e-3))
        << i;
  }
}

// Arm lengths ℓ_i(x, c) = |B_i(x) − (c_i, 0)| from the geometry alone (B12 = C − d u,
// B34 = C + d u), for numerical differentiation.
Eigen::Vector4d arm_lengths(const Geometry& g, const Eigen::Matrix<double, 7, 1>& z) {
  const Eigen::Vector2d u(std::cos(z(2)), std::sin(z(2)));
  Eigen::Vector4d l;
  for (int i = 0; i < kDrives; ++i) {
    const Eigen::Vector2d joint = z.head<2>() + (i < 2 ? -1.0 : 1.0) * g.half_width * u;
    l(i) = (joint - Eigen::Vector2d(z(3 + i), 0.0)).norm();
  }
  return l;
}

using Matrix7 = Eigen::Matrix<double, 7, 7>;
using Vector7 = Eigen::Matrix<double, 7, 1>;

// The linearised compliant machine at rest at (x, q(x)): stiffness k GᵀG with G = ∂ℓ/∂(x, c)
// by central differences, mass diag(m_n, m_n, I_n, m_d ×4).
struct Linearised {
  Matrix7 stiffness, mass;
};

Linearised linearise(const Machine& m, double k, const Vector7& rest) {
  Eigen::Matrix<double, 4, 7> g;
  const double h = 1e-7;
  for (int j = 0; j < 7; ++j) {
    Vector7 up = rest, down = rest;
    up(j) += h;
    down(j) -= h;
    g.col(j) = (arm_lengths(m.geometry, up) - arm_lengths(m.geometry, down)) / (2 * h);
  }
  Linearised lin;
  lin.stiffness = k * g.transpose() * g;
  const Inertia& in = m.inertia;
  Vector7 diag;
  diag << in.nacelle_mass, in.nacelle_mass, in.nacelle_inertia, in.drive_mass, in.drive_mass,
      in.drive_mass, in.drive_mass;
  lin.mass = diag.asDiagonal();
  return lin;
}

TEST(CompliantPlant, AForceStepExcitesTheLinearisedModesAtTheirFrequencies) {
  // No friction, no damping, no amplifier lag: a small internal force step F from rest. The
  // linear answer is the modal sum z(t) − z0 = Σ_j v_j (v_jᵀ F)(1 − cos ω_j t) / ω_j² over
  // K v = ω² M v (vᵀ M v = 1); the three rigid-body modes (ω = 0) take no internal force.
  MachineConfig cfg = example_config();
  cfg.machine.inertia.coulomb_friction = 0.0;
  cfg.machine.inertia.viscous_friction = 0.0;
  cfg.plant.arm_damping = 0.0;
  cfg.plant.amplifier_time_constant = 0.0;
  cfg.plant.encoder_noise = 0.0;
  cfg.plant.force_ripple = 0.0;
  Plant p(cfg, kCentre);
  Vector7 rest;
  rest << kCentre, p.drive_positions();
  const Linearised lin = linearise(p.machine(), cfg.plant.arm_stiffness, rest);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Matrix7> modes(lin.stiffness, lin.mass);
  ASSERT_EQ(modes.info(), Eigen::Success);
  const Eigen::Vector4d f = 0.1 * null_vector(*jacobian(p.machine().geometry, kCentre));
  Vector7 force;
  force << 0.0, 0.0, 0.0, f;
  // Three rigid-body modes, four elastic ones between 5 and 100 Hz with these parameters.
  const double smallest = lin.stiffness.norm() * 1e-9 / lin.mass.norm();
  for (int j = 0; j < 3; ++j) EXPECT_LT(std::abs(modes.eigenvalues()(j)), smallest) << j;
  for (int j = 3; j < 7; ++j) {
    const double hz = std::sqrt(modes.eigenvalues()(j)) / (2 * kPi);
    EXPECT_GT(hz, 5.0) << j;
    EXPECT_LT(hz, 100.0) << j;
  }
  p.command(f);
  double worst = 0.0, amplitude = 0.0;
  const double dt = cfg.control.period;
  for (int n = 1; n <= 400; ++n) {  // 0.2 s: several periods of every mode
    p.advance(dt);
    const double t = n * dt;
    Vector7 expected = Vector7::Zero();
    for (int j = 3; j < 7; ++j) {
      const double w2 = modes.eigenvalues()(j);
      const Vector7 v = modes.eigenvectors().col(j);
      expected += v * (v.dot(force) * (1.0 - std::cos(std::sqrt(w2) * t)) / w2);
    }
    Vector7 z;
    z << p.pose(), p.drive_positions();
    worst = std::max(worst, (z - rest - expected).cwiseAbs().maxCoeff());
    amplitude = std::max(amplitude, expected.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(amplitude, 5e-6);  // micrometres: linear to 1e-5
  EXPECT_LT(worst, 1e-3 * amplitude);
}

TEST(CompliantPlant, StiffArmsTendToTheRigidPlant) {
  // The compliant plant's nacelle differs from the rigid plant's by the arms' deflection,
  // ~ F / (k cos² α): a tenfold stiffness divides the difference by about ten.
  const Segment move = paper_move();
  MachineConfig rigid_config;
  rigid_config.plant.encoder_resolution = 0.0;
  const SimulationResult rigid = simulate(rigid_config, move);
  double previous = 0.0;
  for (double k : {1.0e6, 1.0e7}) {
    MachineConfig cfg;
    cfg.plant.encoder_resolution = 0.0;  // no count-level differences of the closed loops
    cfg.plant.arm_stiffness = k;
    cfg.plant.substeps = required_substeps(cfg.machine, cfg.plant, cfg.control.period) + 10;
    const SimulationResult soft = simulate(cfg, move);
    ASSERT_EQ(soft.samples.size(), rigid.samples.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < soft.samples.size(); ++i)
      worst = std::max(
          worst,
          (soft.samples[i].actual - rigid.samples[i].actual).head<2>().cwiseAbs().maxCoeff());
    // The arms carry at most ~50 N (the nacelle's 2.4 kg at 2 g), cos² α ≥ 0.5 on this move.
    EXPECT_LT(worst, 2.0 * 50.0 / (0.5 * k)) << k;
    if (previous > 0.0) {
      EXPECT_GT(previous / worst, 5.0);
      EXPECT_LT(previous / worst, 20.0);
    }
    previous = worst;
  }
}

TEST(CompliantPlant, TheDefaultsAreTheRigidPlant) {
  // Off by default, and amplitudes of zero switch the features off whatever their other keys.
  const MachineConfig defaults;
  EXPECT_EQ(defaults.plant.arm_stiffness, 0.0);
  EXPECT_EQ(defaults.plant.encoder_noise, 0.0);
  EXPECT_EQ(defaults.plant.force_ripple, 0.0);
  MachineConfig other = defaults;
  other.plant.encoder_noise_seed = 12345;
  other.plant.force_ripple_period = 0.01;
  const Segment move = paper_move();
  const SimulationResult a = simulate(defaults, move), b = simulate(other, move);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    ASSERT_EQ(a.samples[i].actual, b.samples[i].actual) << i;
    ASSERT_EQ(a.samples[i].encoders, b.samples[i].encoders) << i;
  }
  EXPECT_FALSE(Plant(defaults, kCentre).compliant());
}

TEST(CompliantPlant, EncoderNoiseIsGaussianOfTheConfiguredDeviationAndSeeded) {
  MachineConfig cfg = example_config();
  cfg.plant.encoder_resolution = 0.0;  // the noise alone, not its counts
  cfg.plant.encoder_noise = 2e-6;
  cfg.plant.force_ripple = 0.0;  // no cogging: the carriages stay where they are
  Plant a(cfg, kCentre), b(cfg, kCentre);
  cfg.plant.encoder_noise_seed = 7;
  Plant c(cfg, kCentre);
  const DrivePositions q = a.drive_positions();  // at rest, nothing commanded
  const int n = 20000;
  double sum = 0.0, squares = 0.0;
  bool differs = false;
  for (int i = 0; i < n; ++i) {
    a.advance(cfg.control.period);
    b.advance(cfg.control.period);
    c.advance(cfg.control.period);
    ASSERT_EQ(a.encoder_positions(), b.encoder_positions()) << i;
    differs = differs || a.encoder_positions() != c.encoder_positions();
    const DriveVector e = a.encoder_positions() - q;
    sum += e.sum();
    squares += e.squaredNorm();
  }
  EXPECT_TRUE(differs);
  const double samples = 4.0 * n, mean = sum / samples;
  const double deviation = std::sqrt(squares / samples - mean * mean);
  // 80,000 samples: the sample deviation is within 1 % of σ (its own spread 0.25 %), the mean
  // within 3 standard errors (2e-8 m).
  EXPECT_NEAR(deviation, 2e-6, 2e-8);
  EXPECT_LT(std::abs(mean), 3.0 * 2e-6 / std::sqrt(samples));
}

// The quasi-static deflection of the nacelle on its arms at one tick. The arms carry what the
// carriages pass on: the wrench that accelerates the nacelle, M_n ẍ_d, and the whole internal
// force λk (the carriages' own inertia stays on their side of the springs). As drive-level
// forces that is f = J_m⁺ᵀ M_n ẍ_d + λk; each arm gives under its own f_i by f_i / (k cos² α_i)
// (the static test above), and the controller holds the pose its encoders' least squares give
// (J_m⁺ of the carriages) on the setpoint, so the true nacelle is off by
//
//   δx = J_m⁺ K_eff⁻¹ (J_m⁺ᵀ M_n ẍ_d + λk),   K_eff = diag(k cos² α_i).
//
// The λk part is zero only where all four cos² α_i are equal (K_eff⁻¹ k ∥ k ⊥ range J_m), i.e.
// where B12 and B34 are at the same depth, θ = 0 mod π.
Pose quasi_static_deflection(const MachineConfig& cfg, const TickSample& s) {
  const Geometry& g = cfg.machine.geometry;
  const Inertia& in = cfg.machine.inertia;
  const Pose& x = s.desired.pose;
  const Jacobian jm = *jacobian(g, x);
  const Eigen::Matrix<double, 3, kDrives> pinv = (jm.transpose() * jm).inverse() * jm.transpose();
  const Wrench inertial = Wrench(in.nacelle_mass, in.nacelle_mass, in.nacelle_inertia)
                              .cwiseProduct(s.desired.acceleration);
  const DriveForces through_arms = pinv.transpose() * inertial + s.internal * null_vector(jm);
  const ArmJoints b = arm_joints(g, x);
  DriveVector compliance;
  for (int i = 0; i < kDrives; ++i) {
    const double l = g.arm_length[i], y = b.of_drive(i).y();
    compliance(i) = l * l / ((l * l - y * y) * cfg.plant.arm_stiffness);
  }
  return pinv * compliance.cwiseProduct(through_arms);
}

TEST(CompliantPlant, ThePapersMoveTracksToThePapersOrderAndTheStrategiesDiffer) {
  // resources/compliant-plant.toml under each strategy. The controller, on its rigid model,
  // sees its own error of tens of micrometres as on the rigid plant; the true nacelle is off
  // by the arms' deflection, which the quasi-static model above predicts tick by tick. The
  // lowest modes (see the modal test) ring a little over the move's ~2.5 Hz, so the peak of
  // the true error lies within 30 % of the predicted peak, give or take the rigid plant's own
  // error and what the controller sees. Forces stay within the limit, never saturated.
  const MachineConfig base = example_config();
  const Segment move = paper_move();
  Pose true_error[kStrategies], predicted[kStrategies];
  double rigid_y[kStrategies] = {};
  for (int k = 0; k < kStrategies; ++k) {
    MachineConfig cfg = base;
    cfg.control.strategy = static_cast<Strategy>(k);
    MachineConfig rigid_cfg;
    rigid_cfg.control.strategy = cfg.control.strategy;
    const SimulationResult run = simulate(cfg, move), rigid = simulate(rigid_cfg, move);
    ASSERT_TRUE(run.ran());
    const SimulationPeaks& p = run.peaks;
    EXPECT_EQ(run.plant_faults, 0u);
    EXPECT_EQ(p.saturated_ticks, 0);
    EXPECT_LE(p.max_drive_force, cfg.machine.limits.drive_force);
    Pose peak = Pose::Zero();
    for (const TickSample& s : run.samples)
      peak = peak.cwiseMax(quasi_static_deflection(cfg, s).cwiseAbs());
    true_error[k] = p.max_true_error;
    predicted[k] = peak;
    const Pose rigid_error = rigid.peaks.max_true_error, seen = p.max_error;
    for (int a = 0; a < 3; ++a) {
      const double slack = rigid_error(a) + seen(a);
      EXPECT_GT(true_error[k](a), 0.7 * peak(a) - slack)
          << strategy_name(cfg.control.strategy) << a;
      EXPECT_LT(true_error[k](a), 1.3 * peak(a) + slack)
          << strategy_name(cfg.control.strategy) << a;
    }
    // The paper's order: up to its 2.5 mm and 0.5°, and not ten times less (the rigid plant
    // is 20–50 times less).
    EXPECT_GT(true_error[k].x(), 0.25e-3);
    EXPECT_LT(true_error[k].x(), 2.5e-3);
    EXPECT_GT(true_error[k].y(), 0.25e-3);
    EXPECT_LT(true_error[k].y(), 2.5e-3);
    EXPECT_GT(degrees(true_error[k].z()), 0.05);
    EXPECT_LT(degrees(true_error[k].z()), 0.5);
    // What the controller sees stays the rigid plant's order: it cannot see the deflection.
    EXPECT_LT(seen.head<2>().maxCoeff(), 0.2e-3);
    rigid_y[k] = rigid_error.y();
  }
  // The internal force deforms the arms: the minimum infinity norm's λ bends the nacelle more
  // along y than the Euclidean norm's λ = 0, as predicted, where on the rigid plant the
  // strategies track alike.
  const int e = static_cast<int>(Strategy::min_euclidean),
            i = static_cast<int>(Strategy::min_infinity);
  const double predicted_gap = predicted[i].y() - predicted[e].y();
  EXPECT_GT(predicted_gap, 0.1e-3);
  EXPECT_GT(true_error[i].y() - true_error[e].y(), 0.5 * predicted_gap);
  EXPECT_LT(std::abs(rigid_y[i] - rigid_y[e]), 0.01e-3);
}

}  // namespace
}  // namespace archi
