// The paper's move and other moves on an imperfect robot, in closed loop through the
// simulation archi-sim runs: arm lengths and encoder zeros 0.1–1 mm off what the controller
// believes. Every bound below is derived from the error sizes and the nominal model, not
// fitted to the run. Then the README's claim about the force ratio over a range of masses,
// inertias and friction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "archi/model/jacobian.hpp"
#include "archi/model/kinematics.hpp"
#include "archi/motion/simulation.hpp"
#include "archi/trajectory/path.hpp"

namespace archi {
namespace {

const Pose kPaperFrom(0.95, -0.5, kPi / 2.0);
const Pose kPaperTo(1.35, -0.65, 0.0);

struct Move {
  const char* name;
  std::vector<Segment> segments;
};

std::vector<Move> moves() {
  const Pose centre(1.15, -0.55, 0.0);
  return {
      {"the paper's move", {line_segment(kPaperFrom, kPaperTo, 0.4, Profile::sine_ramp)}},
      {"full turn at (1.15, -0.55), 0.8 s",
       {line_segment(centre, centre + Pose(0, 0, 2 * kPi), 0.8)}},
      {"half a turn while crossing, 0.5 s",
       {line_segment(Pose(0.95, -0.5, 0), Pose(1.35, -0.65, kPi), 0.5)}},
      {"up and down the workspace, 0.35 s",
       {line_segment(Pose(1.15, -0.4, 0), Pose(1.15, -0.7, kPi / 4), 0.35)}},
      {"a 100 mm circle turning once, quintic 1.2 s",
       {arc_segment(Pose(1.25, -0.55, 0), Pose(1.25, -0.55, 2 * kPi), centre.head<2>(), 1, 1.2,
                    Profile::quintic)}},
  };
}

// Errors of size δ with mixed signs, on every arm and every encoder.
MachineConfig imperfect(double delta, Strategy s) {
  MachineConfig c;
  c.control.strategy = s;
  c.plant.arm_length_error = {delta, -0.5 * delta, 0.8 * delta, -delta};
  c.plant.drive_offset = {-0.7 * delta, delta, 0.3 * delta, -0.6 * delta};
  return c;
}

// First order in the errors. What the encoders read differs from the nominal inverse model of
// the true pose by |δq_i| ≤ |o_i| + (L_i/s_i) |δL_i| (q_i = x_b + σ_i s_i − o_i,
// ∂s_i/∂L_i = L_i/s_i); the least-squares forward model then errs by δx = J_m⁺ δq, per axis
// at most (|J_m⁺| |δq|)_a.
Pose pose_bias_bound(const MachineConfig& c, const Pose& x) {
  const Geometry& g = c.machine.geometry;
  const ArmJoints b = arm_joints(g, x);
  DriveVector dq;
  for (int i = 0; i < kDrives; ++i) {
    const double y = b.of_drive(i).y(), l = g.arm_length[i];
    dq(i) = std::abs(c.plant.drive_offset[i]) +
            l / std::sqrt(l * l - y * y) * std::abs(c.plant.arm_length_error[i]);
  }
  const Jacobian jm = *jacobian(g, x);
  const Eigen::Matrix3d normal = jm.transpose() * jm;
  const Eigen::Matrix<double, 3, 4> pinv = normal.inverse() * jm.transpose();
  return pinv.cwiseAbs() * dq;
}

// |J_trueᵀ k| per axis, k the controller's null vector at the measured pose x̂, the true
// Jacobian at the true pose x = x̂ + δx. The first column of J_m is all ones on any robot, so
// Fx = Σ k_i·0 = 0. Row i's second entry −σ_i y_b/s_i changes by at most
// (|y_b| L/s³)|δL_i| + (L²/s³)(|δy| + d|δθ|); the third, ∂x_b/∂θ − σ_i (y_b/s_i) ∂y_b/∂θ with
// |∂B/∂θ| = d, by at most d(1 + |y_b/s|)|δθ| + d·(the second's change). Times Σ|k_i|, and 1.5
// for the second-order terms.
Wrench leak_per_newton_bound(const MachineConfig& c, const Pose& measured, const Pose& actual) {
  const Geometry& g = c.machine.geometry;
  const ArmJoints b = arm_joints(g, measured);
  const Pose dx = (actual - measured).cwiseAbs();
  const DriveVector k = null_vector(*jacobian(g, measured));
  double fy = 0.0, mz = 0.0;
  for (int i = 0; i < kDrives; ++i) {
    const double y = std::abs(b.of_drive(i).y()), l = g.arm_length[i];
    const double s = std::sqrt(l * l - y * y), s3 = s * s * s;
    const double d2 = y * l / s3 * std::abs(c.plant.arm_length_error[i]) +
                      l * l / s3 * (dx.y() + g.half_width * dx.z());
    const double d3 = g.half_width * (1.0 + y / s) * dx.z() + g.half_width * d2;
    fy += std::abs(k(i)) * d2;
    mz += std::abs(k(i)) * d3;
  }
  return 1.5 * Wrench(0.0, fy, mz);
}

struct ClosedLoop {
  SimulationResult result;
  Pose max_true_error = Pose::Zero();  // |x_d − x| on the true pose
  Pose max_bias = Pose::Zero();        // |x̂ − x|: the forward model on the imperfect robot
  Pose bias_bound = Pose::Zero();      // max over the run of pose_bias_bound
  int leak_checked = 0;
};

ClosedLoop run(const MachineConfig& c, const std::vector<Segment>& motion) {
  ClosedLoop r;
  r.result = simulate(c, motion);
  EXPECT_TRUE(r.result.ran()) << r.result.plan.reason;
  for (const TickSample& s : r.result.samples) {
    if (!s.pose_valid) continue;
    r.max_true_error = r.max_true_error.cwiseMax((s.desired.pose - s.actual).cwiseAbs());
    r.max_bias = r.max_bias.cwiseMax((s.measured - s.actual).cwiseAbs());
    r.bias_bound = r.bias_bound.cwiseMax(pose_bias_bound(c, s.actual));
    const Wrench bound = std::abs(s.internal) * leak_per_newton_bound(c, s.measured, s.actual);
    EXPECT_LE(std::abs(s.internal_wrench.x()), 1e-9 * (1.0 + std::abs(s.internal)));
    EXPECT_LE(std::abs(s.internal_wrench.y()), bound.y() + 1e-9) << "at " << s.time << " s";
    EXPECT_LE(std::abs(s.internal_wrench.z()), bound.z() + 1e-9) << "at " << s.time << " s";
    ++r.leak_checked;
  }
  return r;
}

TEST(ImperfectRobot, TracksWithinTheKinematicBiasOfItsErrors) {
  const double resolution = PlantSettings{}.encoder_resolution;
  std::ostringstream table;
  for (const Move& m : moves()) {
    for (int s = 0; s < kStrategies; ++s) {
      const Strategy strategy = static_cast<Strategy>(s);
      const ClosedLoop perfect = run(imperfect(0.0, strategy), m.segments);
      for (const double delta : {1e-4, 1e-3}) {
        const MachineConfig c = imperfect(delta, strategy);
        const ClosedLoop r = run(c, m.segments);
        const std::string what = std::string(m.name) + ", " + std::string(strategy_name(strategy)) +
                                 ", δ = " + std::to_string(delta * 1e3) + " mm";
        EXPECT_EQ(r.result.plant_faults, 0u) << what;
        EXPECT_EQ(r.result.peaks.saturated_ticks, 0) << what;
        // The forward model's error on this robot: within its first-order bound (plus the
        // encoder counts), and really there (the errors reach the loop).
        // (1.2 for the second order; encoder counts of 1 µm through J_m⁺, whose rows sum to
        // at most 1 on x and y and 20 rad/m on θ here.)
        const Pose bias = 1.2 * r.bias_bound + Pose(2.0, 2.0, 40.0) * resolution;
        for (int a = 0; a < 3; ++a) EXPECT_LE(r.max_bias(a), bias(a)) << what << ", axis " << a;
        EXPECT_GT(r.max_bias.head<2>().maxCoeff(), 0.3 * delta)
            << what << ": the errors do not reach the loop";
        // The true tracking error: the perfect robot's, plus the bias the controller cannot see.
        for (int a = 0; a < 3; ++a)
          EXPECT_LE(r.max_true_error(a), perfect.max_true_error(a) + bias(a))
              << what << ", axis " << a;
        if (s == 2 && delta == 1e-3)
          table << m.name << ": true error " << r.max_true_error.head<2>().maxCoeff() * 1e3
                << " mm, " << r.max_true_error.z() * 180 / kPi << "°, bias bound "
                << r.bias_bound.head<2>().maxCoeff() * 1e3 << " mm, "
                << r.bias_bound.z() * 180 / kPi << "°, internal wrench "
                << r.result.peaks.max_internal_wrench.y() << " N, "
                << r.result.peaks.max_internal_wrench.z() << " N·m for |λ| ≤ "
                << r.result.peaks.max_internal << " N\n";
      }
    }
  }
  RecordProperty("infinity_at_1mm", table.str());
  std::cout << table.str();
}

// The force ratios of the paper survive 0.1–1 mm of error: the infinity strategy still needs
// 80–90 % of the Euclidean one's peak on the paper's move, and two-arm no less than Euclid.
TEST(ImperfectRobot, KeepsThePapersForceRatios) {
  const std::vector<Segment> paper = moves().front().segments;
  for (const double delta : {1e-4, 5e-4, 1e-3}) {
    double peak[kStrategies];
    for (int s = 0; s < kStrategies; ++s)
      peak[s] = run(imperfect(delta, static_cast<Strategy>(s)), paper).result.peaks.max_drive_force;
    EXPECT_GE(peak[0] / peak[1], 1.0) << "δ = " << delta;
    EXPECT_GT(peak[2] / peak[1], 0.80) << "δ = " << delta;
    EXPECT_LT(peak[2] / peak[1], 0.90) << "δ = " << delta;
  }
}

// A preload is all internal force: on a perfect robot only the encoder counts (1 µm) let any
// of it reach the nacelle; on an imperfect one a part of the errors' order, within the
// per-tick bound that run() checks.
TEST(ImperfectRobot, APreloadReachesTheNacelleOnlyThroughTheErrors) {
  const std::vector<Segment> paper = moves().front().segments;
  double leak[2];
  int n = 0;
  for (const double delta : {0.0, 1e-3}) {
    MachineConfig c = imperfect(delta, Strategy::two_arm);
    c.control.preload = 50.0;
    const ClosedLoop r = run(c, paper);
    EXPECT_GT(r.result.peaks.max_internal, 20.0);
    leak[n++] = r.result.peaks.max_internal_wrench.tail<2>().maxCoeff();
  }
  EXPECT_LT(leak[0], 1e-3);            // |λ| · O(1 µm) per metre
  EXPECT_GT(leak[1], 10.0 * leak[0]);  // the errors, not the counts
  RecordProperty("leak_perfect_vs_1mm", std::to_string(leak[0]) + " / " + std::to_string(leak[1]));
}

// README: the infinity/Euclidean ratio of the paper's move over nacelle masses of 1.5–4 kg,
// inertias of 0.005–0.02 kg·m² and Coulomb friction of 0–10 N. (It once claimed 0.84–0.88;
// this grid measured 0.832–0.901.)
TEST(ForceRatio, StaysWithinTheReadmesRangeOverMassesInertiasAndFriction) {
  const std::vector<Segment> paper = moves().front().segments;
  double lo = 1.0, hi = 0.0;
  for (const double mass : {1.5, 2.4, 4.0})
    for (const double inertia : {0.005, 0.01, 0.02})
      for (const double coulomb : {0.0, 4.0, 10.0}) {
        double peak[kStrategies];
        for (const int s : {1, 2}) {
          MachineConfig c;
          c.machine.inertia.nacelle_mass = mass;
          c.machine.inertia.nacelle_inertia = inertia;
          c.machine.inertia.coulomb_friction = coulomb;
          c.control.strategy = static_cast<Strategy>(s);
          SimulationOptions o;
          o.record = false;
          const SimulationResult r = simulate(c, paper, o);
          ASSERT_TRUE(r.ran()) << r.plan.reason;
          peak[s] = r.peaks.max_drive_force;
        }
        const double ratio = peak[2] / peak[1];
        lo = std::min(lo, ratio);
        hi = std::max(hi, ratio);
        EXPECT_GE(ratio, 0.83) << mass << " kg, " << inertia << " kg·m², " << coulomb << " N";
        EXPECT_LE(ratio, 0.91) << mass << " kg, " << inertia << " kg·m², " << coulomb << " N";
      }
  RecordProperty("ratio_range", std::to_string(lo) + " – " + std::to_string(hi));
  std::cout << "infinity/Euclidean peak ratio: " << lo << " – " << hi << "\n";
}

}  // namespace
}  // namespace archi
