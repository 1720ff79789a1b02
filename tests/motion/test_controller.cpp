// The Cartesian controller: a stable step response over the workspace, strategy changes that
// never step the drive forces, the force limit that keeps the wrench's direction.
#include <gtest/gtest.h>

#include <cmath>

#include "archi/control/cartesian_controller.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/model/kinematics.hpp"
#include "archi/plant/simulated_drives.hpp"

namespace archi {
namespace {

const Pose kCentre(1.15, -0.55, 0.0);

struct StepResponse {
  double overshoot = 0.0;       // largest excursion past the step, as a fraction of it
  double settle_time = 0.0;     // s: last time outside ±5 % of the step
  double late_excursion = 0.0;  // largest |x − target| over the last 100 ms, fraction of the step
  double other_axes = 0.0;      // largest excursion of the other two axes (m or rad)
};

// The controller holding `start` with the setpoint stepped by `amount` on `axis`, for 0.5 s.
StepResponse step_response(const MachineConfig& cfg, const Pose& start, int axis, double amount) {
  SimulatedDrives drives(cfg, start);
  CartesianController ctl(cfg.machine, cfg.control);
  ctl.reset(start);
  Setpoint sp;
  sp.pose = start;
  sp.pose(axis) += amount;
  StepResponse r;
  const int ticks = 1000;
  for (int k = 0; k < ticks; ++k) {
    drives.write(ctl.step(drives.read().position, sp, cfg.control.period).forces);
    const Pose x = drives.plant().pose();
    const double moved = (x(axis) - start(axis)) / amount;
    r.overshoot = std::max(r.overshoot, moved - 1.0);
    if (std::abs(moved - 1.0) > 0.05) r.settle_time = (k + 1) * cfg.control.period;
    if (k >= ticks - 200) r.late_excursion = std::max(r.late_excursion, std::abs(moved - 1.0));
    for (int other = 0; other < 3; ++other)
      if (other != axis) r.other_axes = std::max(r.other_axes, std::abs(x(other) - start(other)));
  }
  return r;
}

TEST(Controller, StepResponseIsWellDampedAtThePapersPoses) {
  // Without friction, so that the loop itself is seen (friction only slows the last microns).
  MachineConfig cfg;
  cfg.machine.inertia.coulomb_friction = 0.0;
  cfg.machine.inertia.viscous_friction = 0.0;
  for (const Pose& p : {Pose(0.95, -0.5, kPi / 2), Pose(1.35, -0.65, 0.0), kCentre}) {
    for (int axis = 0; axis < 3; ++axis) {
      const double amount = axis < 2 ? 0.001 : radians(0.1);
      const StepResponse r = step_response(cfg, p, axis, amount);
      EXPECT_LT(r.overshoot, 0.15) << p.transpose() << " axis " << axis;
      EXPECT_LT(r.settle_time, 0.06) << p.transpose() << " axis " << axis;
      EXPECT_LT(r.late_excursion, 0.02) << p.transpose() << " axis " << axis;
    }
  }
}

TEST(Controller, LoopStaysStableToTheWorkspaceEdgesAndWithTwiceTheGains) {
  // Shallow arms (light y and θ), steep arms (heavy y): the fixed Cartesian gains must still
  // give a decaying response, and keep a gain margin of 2 on kp and kd together.
  MachineConfig cfg;
  cfg.machine.inertia.coulomb_friction = 0.0;
  cfg.machine.inertia.viscous_friction = 0.0;
  for (double scale : {1.0, 2.0}) {
    MachineConfig c = cfg;
    for (int i = 0; i < 3; ++i) c.control.kp[i] *= scale, c.control.kd[i] *= scale;
    for (const Pose& p : {Pose(1.15, -0.245, 0.0), Pose(1.15, -0.29, kPi / 2),
                          Pose(1.15, -0.78, kPi / 2), Pose(1.05, -0.72, kPi / 2)}) {
      for (int axis = 0; axis < 3; ++axis) {
        const double amount = axis < 2 ? 0.001 : radians(0.1);
        const StepResponse r = step_response(c, p, axis, amount);
        EXPECT_LT(r.late_excursion, 0.05)
            << "gains x" << scale << " at " << p.transpose() << " axis " << axis;
      }
    }
  }
}

TEST(Controller, FrictionOnlySlowsTheLastMicrons) {
  const MachineConfig cfg;
  const StepResponse r = step_response(cfg, kCentre, 0, 0.001);
  EXPECT_LT(r.overshoot, 0.15);
  EXPECT_LT(r.late_excursion, 0.05);
  EXPECT_LT(r.other_axes, 2e-5);  // a step in x barely disturbs y and θ
}

// The controller at rest at `pose` asked for a constant wrench (a setpoint offset): returns
// the drive forces of each tick.
class HeldWrench {
 public:
  explicit HeldWrench(ControlSettings s = ControlSettings{}) : ctl_(machine_, with_no_ff(s)) {
    ctl_.reset(kCentre);
    q_ = *inverse_kinematics(machine_.geometry, kCentre);
    sp_.pose = kCentre + Pose(0.0002, -0.0001, 0.002);
  }
  ControlStep tick() { return ctl_.step(q_, sp_, 0.0005); }
  CartesianController& controller() { return ctl_; }
  Wrench wrench_of(const DriveForces& f) const {
    return jacobian(machine_.geometry, kCentre)->transpose() * f;
  }

 private:
  static ControlSettings with_no_ff(ControlSettings s) {
    s.feedforward = false;
    return s;
  }
  Machine machine_;
  CartesianController ctl_;
  DrivePositions q_;
  Setpoint sp_;
};

TEST(Controller, StrategyChangeBlendsWithoutAStep) {
  ControlSettings s;
  s.strategy = Strategy::min_euclidean;
  HeldWrench held(s);
  const DriveForces euclidean = held.tick().forces;
  HeldWrench reference(s);
  reference.controller().select_strategy(Strategy::two_arm, 100.0);
  reference.controller().reset(kCentre);  // a reset applies it at once
  const DriveForces two_arm = reference.tick().forces;
  ASSERT_GT((two_arm - euclidean).cwiseAbs().maxCoeff(), 20.0);  // a change worth blending

  held.controller().select_strategy(Strategy::two_arm, 100.0);
  EXPECT_EQ(held.controller().strategy(), Strategy::two_arm);
  const Wrench w = held.wrench_of(euclidean);
  const int blend_ticks = static_cast<int>(s.strategy_blend_time / 0.0005);
  // A half-cosine blend over n ticks steps at most π/2 · |ΔF| / n per tick.
  const double bound = kPi / 2 * (two_arm - euclidean).cwiseAbs().maxCoeff() / blend_ticks * 1.01;
  DriveForces previous = euclidean;
  for (int k = 0; k < blend_ticks + 5; ++k) {
    const ControlStep c = held.tick();
    EXPECT_LE((c.forces - previous).cwiseAbs().maxCoeff(), bound) << "tick " << k;
    EXPECT_LT((held.wrench_of(c.forces) - w).norm(), 1e-9) << "the blend keeps J_mᵀ F_d";
    previous = c.forces;
  }
  EXPECT_LT((previous - two_arm).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Controller, GoingBackMidBlendRunsTheBlendBackwards) {
  ControlSettings s;
  s.strategy = Strategy::min_euclidean;
  HeldWrench held(s);
  DriveForces previous = held.tick().forces;
  const DriveForces start = previous;
  held.controller().select_strategy(Strategy::two_arm, 50.0);
  double largest = 0.0;
  for (int k = 0; k < 40; ++k) {
    const DriveForces f = held.tick().forces;
    largest = std::max(largest, (f - previous).cwiseAbs().maxCoeff());
    previous = f;
  }
  held.controller().select_strategy(Strategy::min_euclidean, 0.0);  // change of mind
  EXPECT_EQ(held.controller().strategy(), Strategy::min_euclidean);
  for (int k = 0; k < 200; ++k) {
    const DriveForces f = held.tick().forces;
    EXPECT_LE((f - previous).cwiseAbs().maxCoeff(), largest * 1.01 + 1e-9) << "tick " << k;
    previous = f;
  }
  EXPECT_LT((previous - start).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Controller, AThirdChoiceDuringABlendWaitsForItsEnd) {
  ControlSettings s;
  s.strategy = Strategy::min_euclidean;
  HeldWrench held(s);
  held.tick();
  held.controller().select_strategy(Strategy::two_arm, 0.0);
  for (int k = 0; k < 20; ++k) held.tick();
  held.controller().select_strategy(Strategy::min_infinity, 0.0);
  EXPECT_EQ(held.controller().strategy(), Strategy::min_infinity);  // what will be in effect
  for (int k = 0; k < 400; ++k) held.tick();
  HeldWrench direct([&] {
    ControlSettings d = s;
    d.strategy = Strategy::min_infinity;
    return d;
  }());
  EXPECT_LT((held.tick().forces - direct.tick().forces).cwiseAbs().maxCoeff(),
            0.6);  // within the slack
}

TEST(Controller, ForceLimitScalesTheWholeVectorAndKeepsTheWrenchDirection) {
  const Machine m;
  CartesianController ctl(m, ControlSettings{});
  ctl.reset(kCentre);
  const DrivePositions q = *inverse_kinematics(m.geometry, kCentre);
  Setpoint sp;
  sp.pose = kCentre + Pose(0.01, 0.01, 0.1);  // far: kp·e is thousands of newtons
  const ControlStep c = ctl.step(q, sp, 0.0005);
  ASSERT_TRUE(c.pose_valid);
  EXPECT_TRUE(c.saturated);
  EXPECT_TRUE(c.distribution.exceeds_limit);
  EXPECT_NEAR(c.forces.cwiseAbs().maxCoeff(), m.limits.drive_force, 1e-9);
  const Wrench produced = jacobian(m.geometry, kCentre)->transpose() * c.forces;
  EXPECT_NEAR(produced.normalized().dot(c.wrench.normalized()), 1.0, 1e-12);
  EXPECT_LT(produced.norm(), c.wrench.norm());
}

TEST(Controller, NoPoseNoForce) {
  const Machine m;
  CartesianController ctl(m, ControlSettings{});
  ctl.reset(kCentre);
  Setpoint sp;
  sp.pose = kCentre;
  const ControlStep nan = ctl.step(DrivePositions::Constant(std::nan("")), sp, 0.0005);
  EXPECT_FALSE(nan.pose_valid);
  EXPECT_EQ(nan.forces, DriveForces::Zero());
  // Drives 1 and 2 crossed: no pose has these positions.
  const ControlStep crossed = ctl.step(DrivePositions(1.3, 0.9, 0.6, 1.6), sp, 0.0005);
  EXPECT_FALSE(crossed.pose_valid);
  EXPECT_EQ(crossed.forces, DriveForces::Zero());
  // And a bad setpoint is not followed either.
  sp.pose.x() = std::nan("");
  EXPECT_FALSE(ctl.step(*inverse_kinematics(m.geometry, kCentre), sp, 0.0005).pose_valid);
}

TEST(Controller, MeasuredVelocityFollowsTheTrueOne) {
  // Drive the plant with a constant internal-free wrench and compare the estimate (J_m⁺ of
  // differentiated 1 µm encoders) with the plant's velocity half a tick earlier.
  MachineConfig cfg;
  SimulatedDrives drives(cfg, kCentre);
  CartesianController ctl(cfg.machine, cfg.control);
  ctl.reset(kCentre);
  Setpoint sp;
  double worst = 0.0;
  PoseRate before = PoseRate::Zero();
  for (int k = 0; k < 300; ++k) {
    const double t = k * cfg.control.period;
    sp.pose =
        kCentre + Pose(0.05 * std::sin(10 * t), 0.03 * std::sin(7 * t), 0.3 * std::sin(9 * t));
    const PoseRate now = drives.plant().velocity();
    const ControlStep c = ctl.step(drives.read().position, sp, cfg.control.period);
    if (k > 1)
      worst = std::max(
          worst, (c.measured_velocity - 0.5 * (now + before)).head<2>().cwiseAbs().maxCoeff());
    before = now;
    drives.write(c.forces);
  }
  EXPECT_LT(worst, 0.005);  // m/s: a few counts per tick
}

}  // namespace
}  // namespace archi
