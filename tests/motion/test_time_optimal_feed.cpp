// The time-optimal feed (trajectory/time_optimal_feed.hpp) against independent references: a
// brute-force search of the admissible (ṡ², s̈) through the model and the distributions
// themselves, the closed form of a straight line under one force limit, and the planned motion
// replayed through the plan check and the simulated plant.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/model/dynamics.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/model/workspace.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/motion/simulation.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"
#include "archi/trajectory/time_optimal_feed.hpp"

namespace archi {
namespace {

const Segment& paper_path() {
  static const Segment path = paper_move_segment();
  return path;
}

// The drive forces at (s, ṡ² = x, s̈ = u) the way the controller computes them: the setpoint,
// inverse dynamics, friction of the drive speeds, then the strategy (the minimum infinity norm
// at its exact optimum). Knows nothing of the planner's rows.
DriveForces forces_at(const Machine& m, Strategy strategy, const Segment& path, double s, double x,
                      double u, DriveVelocities* speeds) {
  const PathDerivatives d = derivatives_along(path, s);
  const PoseRate velocity = d.first * std::sqrt(x);
  const PoseRate acceleration = d.first * u + d.second * x;
  const Jacobian jm = *jacobian(m.geometry, d.pose);
  *speeds = jm * velocity;
  const Wrench w = *inverse_dynamics(m, d.pose, velocity, acceleration);
  const DriveForces fric = friction(m.inertia, *speeds);
  ForceDistribution distribution(m, 0.0, 0.0);
  return distribution.distribute(strategy, d.pose, jm, w, 0.0, fric).forces;
}

bool admissible(const Machine& m, Strategy strategy, const Segment& path, double s, double x,
                double u) {
  DriveVelocities speeds;
  const DriveForces f = forces_at(m, strategy, path, s, x, u, &speeds);
  return f.cwiseAbs().maxCoeff() <= m.limits.drive_force &&
         speeds.cwiseAbs().maxCoeff() <= m.limits.drive_speed;
}

FeedConstraints planner_rows(const Machine& m, Strategy strategy, const Segment& path, double s) {
  FeedConstraints raw;
  EXPECT_TRUE(feed_constraints(m, strategy, 0.0, path, s, m.limits.drive_force,
                               m.limits.drive_speed, &raw));
  return eliminate_internal_force(raw);
}

// (a) On a grid of ṡ², the admissible s̈ found by scanning (brute force through the model) is
// the planner's interval: exactly without friction (its rows are then exact), and containing it
// with friction (whose bounds are conservative).
void expect_brute_force_agrees(const Machine& m, bool exact) {
  for (int si = 0; si <= 4; ++si) {
    const double s = 0.05 + 0.225 * si;
    for (int strategy = 0; strategy < kStrategies; ++strategy) {
      const auto st = static_cast<Strategy>(strategy);
      const FeedConstraints rows = planner_rows(m, st, paper_path(), s);
      for (int xi = 1; xi <= 12; ++xi) {
        const double x = rows.max_state * (xi - 0.01) / 12.0;  // inside the speed limit
        const FeedInterval planned = acceleration_range(rows, x);
        // Scan u over a range wide enough for any admissible s̈ on this path.
        constexpr int kSteps = 4000;
        constexpr double kSpan = 400.0;
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (int k = 0; k <= kSteps; ++k) {
          const double u = -kSpan + 2.0 * kSpan * k / kSteps;
          if (!admissible(m, st, paper_path(), s, x, u)) continue;
          lo = std::min(lo, u);
          hi = std::max(hi, u);
        }
        const double grid = 2.0 * kSpan / kSteps;
        SCOPED_TRACE(testing::Message() << "s " << s << " strategy " << strategy << " x " << x);
        ASSERT_FALSE(planned.empty());
        ASSERT_LE(hi, kSpan - grid) << "scan range too small";
        // Whatever the planner admits, the model admits.
        EXPECT_TRUE(admissible(m, st, paper_path(), s, x, planned.hi - 1e-9));
        EXPECT_TRUE(admissible(m, st, paper_path(), s, x, planned.lo + 1e-9));
        if (exact) {
          EXPECT_NEAR(planned.hi, hi, grid);
          EXPECT_NEAR(planned.lo, lo, grid);
        } else {
          // Conservative by at most the friction's bound (a few newtons over the arm's gain).
          EXPECT_GE(planned.hi, hi - 0.03 * (hi - lo));
          EXPECT_LE(planned.lo, lo + 0.03 * (hi - lo));
        }
      }
    }
  }
}

TEST(TimeOptimalFeed, PerPointConstraintsMatchABruteForceSearchWithoutFriction) {
  Machine m;
  m.inertia.coulomb_friction = 0.0;
  m.inertia.viscous_friction = 0.0;
  expect_brute_force_agrees(m, true);
}

TEST(TimeOptimalFeed, PerPointConstraintsAreSafeAndTightWithFriction) {
  expect_brute_force_agrees(Machine{}, false);
}

// The planner's largest ṡ² at a point (its 2-variable LP) against a scan over (ṡ², s̈).
TEST(TimeOptimalFeed, LargestStateMatchesABruteForceSearch) {
  Machine m;
  m.inertia.coulomb_friction = 0.0;
  m.inertia.viscous_friction = 0.0;
  m.limits.drive_force = 60.0;  // so that the forces, not the speeds, bound ṡ² somewhere
  const Segment path = line_segment(kPaperMoveStart, kPaperMoveEnd, 1.0);
  for (const double s : {0.1, 0.5, 0.9}) {
    for (int strategy = 0; strategy < kStrategies; ++strategy) {
      const auto st = static_cast<Strategy>(strategy);
      const FeedConstraints rows = planner_rows(m, st, path, s);
      Eigen::Vector2d best;
      ASSERT_TRUE(solve_feed_lp(rows, 0.01, {-1e9, 1e9}, Eigen::Vector2d(0.0, 1.0), &best));
      double brute = 0.0;
      constexpr int kX = 600, kU = 600;
      for (int xi = 0; xi <= kX; ++xi) {
        const double x = rows.max_state * xi / kX;
        for (int ui = 0; ui <= kU && brute < x; ++ui) {
          const double u = -200.0 + 400.0 * ui / kU;
          if (admissible(m, st, path, s, x, u)) brute = x;
        }
      }
      SCOPED_TRACE(testing::Message() << "s " << s << " strategy " << strategy);
      EXPECT_NEAR(best.y(), brute, rows.max_state / kX + 1e-3 * brute);
    }
  }
}

// (b) Along x at fixed y and θ J_m is constant (it depends on y and θ only), so every drive
// force is the strategy's constant gain times ẍ: without friction and speed limit the fastest
// feed is bang-bang at a = F_max / gain, t = 2 √(L / a).
TEST(TimeOptimalFeed, StraightLineUnderOneForceLimitIsBangBang) {
  Machine m;
  m.inertia.coulomb_friction = 0.0;
  m.inertia.viscous_friction = 0.0;
  m.limits.drive_speed = 1e3;
  const Pose from(1.0, -0.55, radians(60.0)), to(1.2, -0.55, radians(60.0));
  ASSERT_TRUE(check_workspace(m, from).ok());
  ASSERT_TRUE(check_workspace(m, to).ok());
  const Segment path = line_segment(from, to, 1.0);
  const double length = path_length(path);
  const Jacobian jm = *jacobian(m.geometry, from);
  for (int strategy = 0; strategy < kStrategies; ++strategy) {
    const auto st = static_cast<Strategy>(strategy);
    ForceDistribution distribution(m, 0.0, 0.0);
    const Wrench unit = *inverse_dynamics(m, from, PoseRate::Zero(), PoseRate(1.0, 0.0, 0.0));
    const double gain =
        distribution.distribute(st, from, jm, unit).forces.cwiseAbs().maxCoeff();  // N per m/s²
    const double a = m.limits.drive_force / gain;
    const double expected = 2.0 * std::sqrt(length / a);
    FeedPlanOptions options;
    options.strategy = st;
    options.intervals = 400;
    const FeedPlan plan = plan_time_optimal_feed(m, path, options);
    SCOPED_TRACE(testing::Message() << "strategy " << strategy);
    EXPECT_NEAR(plan.duration, expected, 2e-3 * expected);
    // Peak speed at the middle: a t/2.
    EXPECT_NEAR(plan.points[200].rate * length, a * expected / 2.0, 5e-3 * a * expected);
    EXPECT_EQ(plan.points[100].limit, FeedLimit::drive_force);
  }
}

// Replays a plan of the paper's path through the plan check and the simulated plant
// (controller, distribution, friction, the amplifiers' lag and limit).
struct Replay {
  FeedPlan plan;
  PlanVerdict verdict;
  SimulationResult run;
  MachineConfig config;
};

// What the planner leaves to the controller (docs/time-optimal-feed.md, "Headroom"): the
// library's force and speed headroom, and a 10 ms moving average for a force rise the amplifiers
// follow.
const double kForceBudget = FeedHeadroom{}.force, kSpeedBudget = FeedHeadroom{}.speed;
constexpr double kSmoothing = 0.01;

Replay replay(Strategy strategy) {
  Replay r;
  r.config.control.strategy = strategy;
  // The planner does not budget for a feed change nor for λ's rate bound yet
  // (docs/time-optimal-feed.md): a slow feed ramp keeps the plan check's feed-change corners at
  // the programmed feed, and λ may follow a time-optimal force rise (20 N a tick, not 2).
  r.config.control.feed_ramp_time = 100.0;
  r.config.control.lambda_rate = 20.0;
  FeedPlanOptions options;
  options.strategy = strategy;
  options.force_limit = kForceBudget * r.config.machine.limits.drive_force;
  options.speed_limit = kSpeedBudget * r.config.machine.limits.drive_speed;
  r.plan = plan_time_optimal_feed(r.config.machine, paper_path(), options);
  const std::vector<Segment> motion = feed_segments(paper_path(), r.plan, kSmoothing);
  r.verdict = check_plan(r.config.machine, r.config.control, motion);
  SimulationOptions sim;
  sim.record = false;
  r.run = simulate(r.config, motion, sim);
  return r;
}

// (c) The plan is accepted by the plan check, runs on the plant without saturating or passing
// any limit, and uses the force limit (≥ 95 % on the plant, all but 1 % of the planner's budget
// in the plan check's prediction): it is time-optimal, not merely safe.
TEST(TimeOptimalFeed, PlannedMotionKeepsEveryLimitOnThePlantAndUsesTheForceLimit) {
  for (int strategy = 0; strategy < kStrategies; ++strategy) {
    const auto st = static_cast<Strategy>(strategy);
    const Replay r = replay(st);
    const Limits& lim = r.config.machine.limits;
    SCOPED_TRACE(testing::Message() << "strategy " << strategy);
    ASSERT_TRUE(r.verdict.ok) << r.verdict.reason;
    ASSERT_TRUE(r.run.ran());
    EXPECT_LE(r.verdict.peak_drive_force, kForceBudget * lim.drive_force * 1.005);
    EXPECT_GE(r.verdict.peak_drive_force, 0.99 * kForceBudget * lim.drive_force);
    EXPECT_LE(r.verdict.peak_drive_speed, lim.drive_speed);
    EXPECT_EQ(r.run.peaks.saturated_ticks, 0);
    EXPECT_LE(r.run.peaks.max_drive_force, lim.drive_force);
    EXPECT_GE(r.run.peaks.max_drive_force, 0.95 * lim.drive_force);
    EXPECT_LE(r.run.peaks.peak_drive_speed, lim.drive_speed);
    EXPECT_EQ(r.run.plant_faults, 0U);
    EXPECT_LT(r.run.peaks.max_error.head<2>().cwiseAbs().maxCoeff(),
              0.1 * r.config.control.following_error);
    std::printf(
        "%-9s planned %.4f s (+ %.3f s smoothing), plan check peak %.1f N, plant peak "
        "%.1f N, %.2f m/s, error %.3f mm\n",
        std::string(strategy_name(st)).c_str(), r.plan.duration, kSmoothing,
        r.verdict.peak_drive_force, r.run.peaks.max_drive_force, r.run.peaks.peak_drive_speed,
        1e3 * r.run.peaks.max_error.head<2>().cwiseAbs().maxCoeff());
  }
}

// (d) The paper's claim made productive: at the same force limit the minimum infinity norm
// plans the paper's path faster than the two-arm and the Euclidean strategies. At the machine's
// 750 N the drive speeds bind over most of the path and the gain is the acceleration phases';
// at a lower force limit the forces bind longer and the gain grows.
TEST(TimeOptimalFeed, InfinityNormPlansThePapersPathFastest) {
  const Machine m;
  for (const double force_limit : {750.0, 100.0}) {
    double duration[kStrategies];
    for (int strategy = 0; strategy < kStrategies; ++strategy) {
      FeedPlanOptions options;
      options.strategy = static_cast<Strategy>(strategy);
      options.force_limit = force_limit;
      duration[strategy] = plan_time_optimal_feed(m, paper_path(), options).duration;
      std::printf("%.0f N %-9s %.4f s\n", force_limit,
                  std::string(strategy_name(options.strategy)).c_str(), duration[strategy]);
    }
    const double gain = force_limit == 750.0 ? 0.995 : 0.97;
    const int inf = static_cast<int>(Strategy::min_infinity);
    EXPECT_LT(duration[inf], gain * duration[static_cast<int>(Strategy::min_euclidean)]);
    EXPECT_LT(duration[inf], gain * duration[static_cast<int>(Strategy::two_arm)]);
  }
}

TEST(TimeOptimalFeed, SegmentsAreTheSmoothedPlanJoinedContinuously) {
  const FeedPlan plan = plan_time_optimal_feed(Machine{}, paper_path());
  constexpr double kTestSmoothing = 0.02;
  const std::vector<Segment> motion = feed_segments(paper_path(), plan, kTestSmoothing, 0.002);
  EXPECT_EQ(motion.front().start, paper_path().start);
  EXPECT_EQ(motion.back().end, paper_path().end);
  double t = 0.0, peak = 0.0, plan_peak = 0.0;
  for (const FeedSample& p : plan.points)
    plan_peak =
        std::max(plan_peak, derivatives_along(paper_path(), p.s).first.head<2>().norm() * p.rate);
  for (std::size_t i = 0; i + 1 < motion.size(); ++i) {
    t += motion[i].duration;
    const Setpoint end = sample(motion[i], motion[i].duration);
    const Setpoint start = sample(motion[i + 1], 0.0);
    EXPECT_LT((end.velocity - start.velocity).norm(), 1e-9);
    EXPECT_LT((end.acceleration - start.acceleration).norm(), 1e-6);
    peak = std::max(peak, end.velocity.head<2>().norm());
  }
  EXPECT_NEAR(t + motion.back().duration, plan.duration + kTestSmoothing, 1e-9);
  // The moving average never speeds up, and keeps the cruise of the plan.
  EXPECT_LE(peak, plan_peak * (1.0 + 1e-6));
  EXPECT_GE(peak, 0.98 * plan_peak);
}

TEST(TimeOptimalFeed, RefusesWhatItCannotPlanAndSaysWhy) {
  const Machine m;
  FeedPlanOptions options;
  options.force_limit = 2.0 * m.limits.drive_force;
  EXPECT_THROW(plan_time_optimal_feed(m, paper_path(), options), FeedPlanError);
  options = {};
  options.intervals = 1;
  EXPECT_THROW(plan_time_optimal_feed(m, paper_path(), options), FeedPlanError);
  options = {};
  options.force_limit = 1.0;  // below the Coulomb friction: not even a creep is possible
  try {
    plan_time_optimal_feed(m, paper_path(), options);
    ADD_FAILURE() << "planned below friction";
  } catch (const FeedPlanError& e) {
    EXPECT_NE(std::string(e.what()).find("force limit"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace archi
