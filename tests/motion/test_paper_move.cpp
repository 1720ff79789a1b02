// The paper's experiment (Marquet et al., DETC 2002, IV.3) end to end against the plant, and
// the same claims on other feasible moves.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "archi/distribution/force_distribution.hpp"
#include "archi/model/dynamics.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/motion/simulation.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

const Pose kPaperFrom = kPaperMoveStart;
const Pose kPaperTo = kPaperMoveEnd;
const Segment kPaperMove = line_segment(kPaperFrom, kPaperTo, 0.4, Profile::sine_ramp);

SimulationPeaks run(const std::vector<Segment>& motion, Strategy s, bool feedforward = true) {
  MachineConfig cfg;
  cfg.control.strategy = s;
  cfg.control.feedforward = feedforward;
  SimulationOptions opt;
  opt.record = false;
  const SimulationResult r = simulate(cfg, motion, opt);
  EXPECT_TRUE(r.ran()) << r.plan.reason;
  EXPECT_EQ(r.plant_faults, 0u);
  return r.peaks;
}

// What the paper reports for every strategy, and what the machine must never exceed.
void expect_paper_limits(const SimulationPeaks& p, const std::string& what) {
  const Limits lim;
  EXPECT_LT(p.max_error.x(), 0.0025) << what;
  EXPECT_LT(p.max_error.y(), 0.0025) << what;
  EXPECT_LT(p.max_error.z(), radians(0.5)) << what;
  EXPECT_LE(p.max_drive_force, lim.drive_force) << what;
  EXPECT_LE(p.peak_drive_speed, lim.drive_speed) << what;
  EXPECT_EQ(p.saturated_ticks, 0) << what;
  EXPECT_EQ(p.invalid_pose_ticks, 0) << what;
}

TEST(PaperMove, ReproducesTheForceRatiosOfThePaper) {
  for (bool ff : {true, false}) {
    SimulationPeaks p[kStrategies];
    for (int s = 0; s < kStrategies; ++s) {
      p[s] = run({kPaperMove}, static_cast<Strategy>(s), ff);
      expect_paper_limits(p[s], std::string(strategy_name(static_cast<Strategy>(s))) +
                                    (ff ? " with feed-forward" : " PD only"));
    }
    const double euclidean = p[1].max_drive_force;
    const double two_arm = p[0].max_drive_force / euclidean,
                 infinity = p[2].max_drive_force / euclidean;
    // Paper: 152 N (+8 %), 141 N, 120 N (−15 %).
    EXPECT_GE(two_arm, 1.0) << "feed-forward " << ff;
    EXPECT_LT(two_arm, 1.15) << "feed-forward " << ff;
    EXPECT_GT(infinity, 0.80) << "feed-forward " << ff;
    EXPECT_LT(infinity, 0.90) << "feed-forward " << ff;
    // The same holds for the distributed wrench alone, without the friction feed-forward.
    EXPECT_GE(p[0].max_distributed_force, p[1].max_distributed_force);
    EXPECT_LT(p[2].max_distributed_force / p[1].max_distributed_force, 0.90);
  }
}

TEST(PaperMove, ReachesThePapersSpeedsAndAcceleration) {
  const SimulationPeaks p = run({kPaperMove}, Strategy::min_infinity);
  EXPECT_GT(p.peak_drive_speed, 2.0);           // "above 2 m/s"
  EXPECT_NEAR(p.peak_nacelle_speed, 1.6, 0.1);  // 1.5 m/s on x, 1.6 m/s along the path
  EXPECT_NEAR(p.peak_nacelle_acceleration / kStandardGravity, 2.0, 0.15);  // "2 g"
}

struct Move {
  const char* name;
  std::vector<Segment> segments;
};

std::vector<Move> other_moves() {
  const Pose centre(1.15, -0.55, 0.0);
  const Pose turned = centre + Pose(0, 0, 2 * kPi);
  const Eigen::Vector2d c = centre.head<2>();
  return {
      {"full turn of θ at (1.15, -0.55), sine-ramp 0.8 s", {line_segment(centre, turned, 0.8)}},
      {"full turn of θ, quintic 0.8 s", {line_segment(centre, turned, 0.8, Profile::quintic)}},
      {"the paper's move, quintic 0.5 s",
       {line_segment(kPaperFrom, kPaperTo, 0.5, Profile::quintic)}},
      {"back with a turn the other way, quintic 0.5 s",
       {line_segment(kPaperTo, Pose(0.95, -0.5, -kPi / 2), 0.5, Profile::quintic)}},
      {"up and down the workspace, 0.35 s",
       {line_segment(Pose(1.15, -0.4, 0), Pose(1.15, -0.7, kPi / 4), 0.35)}},
      {"half a turn while crossing, 0.5 s",
       {line_segment(Pose(0.95, -0.5, 0), Pose(1.35, -0.65, kPi), 0.5)}},
      {"a 100 mm circle turning once, quintic 1.2 s",
       {arc_segment(Pose(1.25, -0.55, 0), Pose(1.25, -0.55, 2 * kPi), c, 1, 1.2,
                    Profile::quintic)}},
      {"there and back, two segments",
       {kPaperMove, line_segment(kPaperTo, kPaperFrom, 0.5, Profile::quintic)}},
  };
}

TEST(OtherMoves, TrackWithinTheLimitsAndInfinityNeverNeedsMore) {
  for (const Move& m : other_moves()) {
    SimulationPeaks p[kStrategies];
    for (int s = 0; s < kStrategies; ++s) {
      p[s] = run(m.segments, static_cast<Strategy>(s));
      expect_paper_limits(
          p[s], std::string(m.name) + ", " + std::string(strategy_name(static_cast<Strategy>(s))));
    }
    // Per tick the minimum infinity norm is the least peak; over a run the closed loop's
    // wrenches differ by a fraction of a newton, and the slack allows 0.5 N.
    EXPECT_LE(p[2].max_distributed_force, p[1].max_distributed_force + 1.0) << m.name;
    EXPECT_LE(p[2].max_distributed_force, p[0].max_distributed_force + 1.0) << m.name;
    EXPECT_LE(p[2].max_drive_force, p[1].max_drive_force + 1.0) << m.name;
  }
}

// Along the paper's move at 500 µs ticks, with the wrench of the trajectory's inverse dynamics,
// the drive forces of one strategy and its λ at each tick.
struct OpenLoop {
  std::vector<DriveForces> forces;
  std::vector<double> lambda;
};

OpenLoop distribute_along(const Segment& seg, Strategy s, double slack) {
  const Machine m;
  ForceDistribution dist(m, slack);
  OpenLoop out;
  for (double t = 0.0; t <= seg.duration + 1e-12; t += 0.0005) {
    const Setpoint sp = sample(seg, t);
    const Jacobian jm = *jacobian(m.geometry, sp.pose);
    const Distribution d = dist.distribute(
        s, sp.pose, jm, *inverse_dynamics(m, sp.pose, sp.velocity, sp.acceleration));
    out.forces.push_back(d.forces);
    out.lambda.push_back(d.internal);
  }
  return out;
}

double step_at(const OpenLoop& o, std::size_t k) {
  return (o.forces[k] - o.forces[k - 1]).cwiseAbs().maxCoeff();
}

double largest_step(const OpenLoop& o) {
  double s = 0.0;
  for (std::size_t k = 1; k < o.forces.size(); ++k) s = std::max(s, step_at(o, k));
  return s;
}

TEST(Continuity, NoStrategyStepsMoreThanTheTrajectoryExplains) {
  const OpenLoop euclidean = distribute_along(kPaperMove, Strategy::min_euclidean, 0.5);
  const double bound = 3.0 * largest_step(euclidean) + 2.0;  // ~1.3 N per tick for Euclid
  for (int s = 0; s < kStrategies; ++s) {
    const OpenLoop o = distribute_along(kPaperMove, static_cast<Strategy>(s),
                                        ForceDistribution::kDefaultContinuitySlack);
    EXPECT_LE(largest_step(o), bound) << strategy_name(static_cast<Strategy>(s));
  }
}

TEST(Continuity, TheSlackRemovesTheJumpOfTheExactOptimum) {
  // Where a k_i crosses zero on the drive that carries the peak force, the minimum infinity
  // norm is flat and the exact optimum (slack 0) jumps from one end of it to the other.
  const OpenLoop exact = distribute_along(kPaperMove, Strategy::min_infinity, 0.0);
  const OpenLoop slack = distribute_along(kPaperMove, Strategy::min_infinity,
                                          ForceDistribution::kDefaultContinuitySlack);
  const OpenLoop euclidean = distribute_along(kPaperMove, Strategy::min_euclidean, 0.0);
  std::size_t jump = 1;
  for (std::size_t k = 1; k < exact.lambda.size(); ++k)
    if (std::abs(exact.lambda[k] - exact.lambda[k - 1]) >
        std::abs(exact.lambda[jump] - exact.lambda[jump - 1]))
      jump = k;
  const double t = 0.0005 * static_cast<double>(jump);
  // Such a place exists on this move (t ≈ 0.22 s): λ jumps by several newtons in one tick.
  ASSERT_GT(std::abs(exact.lambda[jump] - exact.lambda[jump - 1]), 2.0) << "at " << t << " s";
  EXPECT_GT(step_at(exact, jump), 1.5 * step_at(euclidean, jump) + 1.0) << "at " << t << " s";
  // With the default slack λ does not move there, and the forces step no more than Euclid's.
  EXPECT_LT(std::abs(slack.lambda[jump] - slack.lambda[jump - 1]), 0.1) << "at " << t << " s";
  EXPECT_LE(step_at(slack, jump), step_at(euclidean, jump) + 0.1) << "at " << t << " s";
}

// The largest drive force step of a closed-loop run of the paper's move under `from`, switched
// to `to` at `switch_at` seconds.
double largest_step_switching(Strategy from, Strategy to, double switch_at, double blend_time,
                              double lambda_rate = ForceDistribution::kDefaultLambdaRate) {
  MachineConfig cfg;
  cfg.control.strategy = from;
  cfg.control.strategy_blend_time = blend_time;
  cfg.control.lambda_rate = lambda_rate;
  MotionSimulation sim(cfg, std::span<const Segment>(&kPaperMove, 1), 0.1);
  while (!sim.done()) {
    if (std::abs(sim.time() - switch_at) < 1e-9) sim.controller().select_strategy(to, 0.0);
    sim.tick();
  }
  return sim.peaks().max_force_step;
}

TEST(StrategySwitch, MidMoveWithoutAStep) {
  const double unswitched =
      largest_step_switching(Strategy::min_euclidean, Strategy::min_euclidean, 0.0, 0.05);
  const double bound = 3.0 * unswitched + 2.0;
  // At the middle of the move and where the forces peak, each way.
  for (double at : {0.2, 0.06, 0.33}) {
    for (auto [from, to] : {std::pair{Strategy::min_euclidean, Strategy::min_infinity},
                            std::pair{Strategy::min_infinity, Strategy::two_arm},
                            std::pair{Strategy::two_arm, Strategy::min_euclidean}}) {
      EXPECT_LE(largest_step_switching(from, to, at, 0.05), bound)
          << strategy_name(from) << " → " << strategy_name(to) << " at " << at << " s";
    }
  }
  // Without the blend and without λ's rate bound the same switch at the force peak steps
  // beyond the bound: the check above can fail. (With the rate bound, λ itself ramps from
  // Euclid's 0 to the optimum, 2 N per tick, and even the unblended switch stays within it.)
  EXPECT_GT(largest_step_switching(Strategy::min_euclidean, Strategy::min_infinity, 0.06, 0.0, 0.0),
            bound);
  EXPECT_LE(largest_step_switching(Strategy::min_euclidean, Strategy::min_infinity, 0.06, 0.0),
            bound);
}

}  // namespace
}  // namespace archi
