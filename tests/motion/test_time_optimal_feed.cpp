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
      FeedInterval best;
      ASSERT_TRUE(feasible_states(rows, 0.01, {-1e9, 1e9}, &best));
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
      EXPECT_NEAR(best.hi, brute, rows.max_state / kX + 1e-3 * brute);
    }
  }
}

// The plan check's feed-change corners at (s, x, u) (plan_check.cpp), computed from the model at
// the setpoint: f² ∈ {0, 1}, ḟ = ±rate, W = f²(ID(x, ẋ, ẍ) − G) + ḟ(ID(x, 0, ẋ) − G) + G,
// friction at rest or at full feed; under the minimum infinity norm its optimum plus the slack
// plus the largest friction. Knows nothing of the planner's rows.
bool admissible_under_feed_changes(const Machine& m, Strategy strategy, const Segment& path,
                                   double s, double x, double u, const ControlSettings& control) {
  const PathDerivatives d = derivatives_along(path, s);
  const PoseRate velocity = d.first * std::sqrt(x);
  const PoseRate acceleration = d.first * u + d.second * x;
  const Jacobian jm = *jacobian(m.geometry, d.pose);
  const PoseRate zero = PoseRate::Zero();
  const Wrench g = *inverse_dynamics(m, d.pose, zero, zero);
  const Wrench w1 = *inverse_dynamics(m, d.pose, velocity, acceleration) - g;
  const Wrench w2 = *inverse_dynamics(m, d.pose, zero, velocity) - g;
  const DriveForces full = friction(m.inertia, DriveVelocities(jm * velocity));
  const double rate = control.feed_ramp_rate();
  for (const double f2 : {0.0, 1.0})
    for (const double fdot : {-rate, rate}) {
      const Wrench w = f2 * w1 + fdot * w2 + g;
      if (strategy == Strategy::min_infinity) {
        const DriveForces base = ForceDistribution::min_euclidean(jm, w);
        const DriveVector k = null_vector(jm);
        const double optimum =
            (base + ForceDistribution::min_infinity_lambda(base, k, 0.0, 0.0) * k)
                .cwiseAbs()
                .maxCoeff();
        if (optimum + control.continuity_slack + full.cwiseAbs().maxCoeff() > m.limits.drive_force)
          return false;
        continue;
      }
      ForceDistribution distribution(m, 0.0, 0.0);
      const DriveForces base = distribution.distribute(strategy, d.pose, jm, w).forces;
      for (const DriveForces& fric : {DriveForces(DriveForces::Zero()), full})
        if ((base + fric).cwiseAbs().maxCoeff() > m.limits.drive_force) return false;
    }
  return true;
}

// (a') With feed changes: on a grid of ṡ², the planner's interval of s̈ (tangents of √x at that
// ṡ²) is admitted by the model at the programmed feed and at every corner of the plan check,
// and is within a few percent of the scan's: safe, and not much slower than needed.
TEST(TimeOptimalFeed, FeedChangeRowsAreSafeAndTightAgainstThePlanChecksCorners) {
  Machine m;
  m.limits.drive_force = 100.0;  // so that the feed-change corners bind
  const ControlSettings control;
  const FeedChange change{control.feed_ramp_rate(), control.continuity_slack, 0.0};
  int compared = 0;
  double worst = 0.0;
  for (const double s : {0.1, 0.3, 0.5, 0.7, 0.9})
    for (int strategy = 0; strategy < kStrategies; ++strategy) {
      const auto st = static_cast<Strategy>(strategy);
      FeedConstraints plain;
      ASSERT_TRUE(feed_constraints(m, st, 0.0, paper_path(), s, m.limits.drive_force,
                                   m.limits.drive_speed, &plain));
      for (int xi = 1; xi <= 8; ++xi) {
        const double x = plain.max_state * (xi - 0.01) / 8.0;
        FeedChange here = change;
        here.tangent_state = x;
        FeedConstraints raw;
        ASSERT_TRUE(feed_constraints(m, st, 0.0, paper_path(), s, m.limits.drive_force,
                                     m.limits.drive_speed, &raw, here));
        const FeedInterval planned = acceleration_range(eliminate_internal_force(raw), x);
        constexpr int kSteps = 4000;
        constexpr double kSpan = 200.0;
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (int k = 0; k <= kSteps; ++k) {
          const double u = -kSpan + 2.0 * kSpan * k / kSteps;
          if (!admissible(m, st, paper_path(), s, x, u) ||
              !admissible_under_feed_changes(m, st, paper_path(), s, x, u, control))
            continue;
          lo = std::min(lo, u);
          hi = std::max(hi, u);
        }
        SCOPED_TRACE(testing::Message() << "s " << s << " strategy " << strategy << " x " << x);
        if (planned.empty()) {
          // Only where the scan finds (almost) nothing either.
          EXPECT_TRUE(!(hi > lo) || hi - lo < 0.05 * kSpan) << lo << " " << hi;
          continue;
        }
        ASSERT_GT(hi, lo) << "the planner admits what the scan does not";
        ASSERT_LE(hi, kSpan - 2.0 * kSpan / kSteps) << "scan range too small";
        for (const double u : {planned.lo + 1e-9, planned.hi - 1e-9}) {
          EXPECT_TRUE(admissible(m, st, paper_path(), s, x, u)) << u;
          EXPECT_TRUE(admissible_under_feed_changes(m, st, paper_path(), s, x, u, control)) << u;
        }
        const double loss = std::max(hi - planned.hi, planned.lo - lo) / (hi - lo);
        worst = std::max(worst, loss);
        EXPECT_LT(loss, 0.1);
        ++compared;
      }
    }
  std::printf("compared %d points: the planner's s̈ interval loses at most %.1f %% of the scan's\n",
              compared, 100.0 * worst);
  EXPECT_GT(compared, 60);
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
  // The planner does not budget for λ's rate bound yet (docs/time-optimal-feed.md): λ may
  // follow a time-optimal force rise (20 N a tick, not 2).
  r.config.control.lambda_rate = 20.0;
  FeedPlanOptions options;
  options.strategy = strategy;
  options.feed_change = {r.config.control.feed_ramp_rate(), r.config.control.continuity_slack, 0.0};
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

// (c) The plan is accepted by the plan check with its default feed ramp (every feed change
// covered), runs on the plant without saturating or passing any limit, and uses the force limit
// (≥ 95 % on the plant, all but 1 % of the planner's budget in the plan check's prediction): it
// is time-optimal, not merely safe.
TEST(TimeOptimalFeed, PlannedMotionKeepsEveryLimitOnThePlantAndUsesTheForceLimit) {
  for (int strategy = 0; strategy < kStrategies; ++strategy) {
    const auto st = static_cast<Strategy>(strategy);
    const Replay r = replay(st);
    const Limits& lim = r.config.machine.limits;
    SCOPED_TRACE(testing::Message() << "strategy " << strategy);
    ASSERT_TRUE(r.verdict.ok) << r.verdict.reason;
    ASSERT_TRUE(r.run.ran());
    // What binds is the programmed force or the force of a feed change (a pause, an override,
    // a stop ramp) at some point: the larger of the two peaks uses the budget. The moving
    // average lifts the feed-change peak a little above it (2 % measured), within the limit.
    const double binding = std::max(r.verdict.peak_drive_force, r.verdict.peak_ramp_force);
    EXPECT_LE(r.verdict.peak_drive_force, kForceBudget * lim.drive_force * 1.005);
    EXPECT_LE(binding, kForceBudget * lim.drive_force * 1.03);
    EXPECT_GE(binding, 0.99 * kForceBudget * lim.drive_force);
    EXPECT_LE(r.verdict.peak_drive_speed, lim.drive_speed);
    EXPECT_EQ(r.run.peaks.saturated_ticks, 0);
    EXPECT_LE(r.run.peaks.max_drive_force, lim.drive_force);
    EXPECT_GE(r.run.peaks.max_drive_force, 0.95 * lim.drive_force);
    EXPECT_LE(r.run.peaks.peak_drive_speed, lim.drive_speed);
    EXPECT_EQ(r.run.plant_faults, 0U);
    EXPECT_LT(r.run.peaks.max_error.head<2>().cwiseAbs().maxCoeff(),
              0.1 * r.config.control.following_error);
    std::printf(
        "%-9s planned %.4f s (+ %.3f s smoothing), plan check peak %.1f N (%.1f N under a "
        "feed change), plant peak %.1f N, %.2f m/s, error %.3f mm\n",
        std::string(strategy_name(st)).c_str(), r.plan.duration, kSmoothing,
        r.verdict.peak_drive_force, r.verdict.peak_ramp_force, r.run.peaks.max_drive_force,
        r.run.peaks.peak_drive_speed, 1e3 * r.run.peaks.max_error.head<2>().cwiseAbs().maxCoeff());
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

// (e) On weak drives (100 N) with the machine's own control settings (0.1 s feed ramp, λ at
// 2 N a tick, 20 ms smoothing), time_optimal_motion() is what the core accepts: the plan check
// passes it under every strategy, every feed change included, and the minimum infinity norm
// runs the paper's path fastest. Planned without the feed-change rows, the same motion is
// refused at a feed change.
TEST(TimeOptimalFeed, OnWeakDrivesThePlanPassesThePlanCheckWithEveryFeedChange) {
  MachineConfig config;
  config.machine.limits.drive_force = 100.0;
  double duration[kStrategies];
  for (int strategy = 0; strategy < kStrategies; ++strategy) {
    config.control.strategy = static_cast<Strategy>(strategy);
    SCOPED_TRACE(testing::Message() << "strategy " << strategy);
    const std::vector<Segment> motion = time_optimal_motion(
        config.machine, config.control, paper_path(), config.path.smoothing_time);
    const PlanVerdict verdict = check_plan(config.machine, config.control, motion);
    ASSERT_TRUE(verdict.ok) << verdict.reason;
    EXPECT_GE(std::max(verdict.peak_drive_force, verdict.peak_ramp_force), 0.85 * 100.0);
    duration[strategy] = motion_duration(motion);
    std::printf("100 N %-9s %.4f s, plan check peak %.1f N (%.1f N under a feed change)\n",
                std::string(strategy_name(config.control.strategy)).c_str(), duration[strategy],
                verdict.peak_drive_force, verdict.peak_ramp_force);

    FeedPlanOptions blind;
    blind.strategy = config.control.strategy;
    blind.force_limit = FeedHeadroom{}.force * 100.0;
    blind.speed_limit = FeedHeadroom{}.speed * config.machine.limits.drive_speed;
    const PlanVerdict refused = check_plan(
        config.machine, config.control,
        feed_segments(paper_path(), plan_time_optimal_feed(config.machine, paper_path(), blind),
                      config.path.smoothing_time));
    EXPECT_FALSE(refused.ok);
    EXPECT_NE(refused.reason.find("if the feed changed here"), std::string::npos) << refused.reason;
  }
  const int inf = static_cast<int>(Strategy::min_infinity);
  EXPECT_LT(duration[inf], 0.96 * duration[static_cast<int>(Strategy::min_euclidean)]);
  EXPECT_LT(duration[inf], 0.96 * duration[static_cast<int>(Strategy::two_arm)]);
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

// A chain of segments planned as one path: the paper's line cut in three pieces is planned as
// the line itself (the same grid but for the points doubled at the joins), its segments lie on
// the pieces they come from, and they join continuously.
TEST(TimeOptimalChain, ALineCutInThreeIsPlannedAsTheLine) {
  const Machine m;
  const Segment& line = paper_path();
  const double cut1 = 0.3, cut2 = 0.7;
  std::vector<Segment> chain = {line_segment(line.start, pose_along(line, cut1), 1.0),
                                line_segment(pose_along(line, cut1), pose_along(line, cut2), 1.0),
                                line_segment(pose_along(line, cut2), line.end, 1.0)};
  for (int k = 0; k < 3; ++k) chain[static_cast<std::size_t>(k)].source_line = 10 + k;
  for (int strategy = 0; strategy < kStrategies; ++strategy) {
    FeedPlanOptions options;
    options.strategy = static_cast<Strategy>(strategy);
    options.intervals = 500;
    const FeedPlan whole = plan_time_optimal_feed(m, line, options);
    const FeedPlan cut = plan_time_optimal_chain(m, chain, {}, options);
    SCOPED_TRACE(testing::Message() << "strategy " << strategy);
    EXPECT_NEAR(cut.duration, whole.duration, 1e-3 * whole.duration);
    ASSERT_EQ(cut.segment_ends.size(), 3u);
    EXPECT_NEAR(cut.segment_ends[0], cut1, 1e-12);
    EXPECT_NEAR(cut.segment_ends[1], cut2, 1e-12);
    const std::vector<Segment> motion = chain_feed_segments(chain, cut, 0.02);
    EXPECT_EQ(motion.front().start, line.start);
    EXPECT_EQ(motion.back().end, line.end);
    int ending_at_a_join = 0;
    for (std::size_t i = 0; i < motion.size(); ++i) {
      const Segment& seg = motion[i];
      const Segment& piece = chain[static_cast<std::size_t>(seg.source_line - 10)];
      // On its piece: both ends between the piece's ends along the line.
      const double along = (piece.end - piece.start).head<2>().norm();
      for (const Pose& end : {seg.start, seg.end})
        EXPECT_LE((end - piece.start).head<2>().norm() + (piece.end - end).head<2>().norm(),
                  along + 1e-9);
      ending_at_a_join += seg.end == chain[0].end || seg.end == chain[1].end ? 1 : 0;
      if (i + 1 == motion.size()) break;
      const Setpoint a = sample(seg, seg.duration), b = sample(motion[i + 1], 0.0);
      EXPECT_LT((a.velocity - b.velocity).norm(), 1e-9);
      EXPECT_LT((a.acceleration - b.acceleration).norm(), 1e-6);
    }
    EXPECT_EQ(ending_at_a_join, 2);
  }
}

// Each piece's cap holds in the plan: ṡ never lets C exceed it, and where the path is long
// enough the feed reaches it (TOPP-RA rides the bound). The smoothed motion lags the plan by up
// to a smoothing time, so it carries the first piece's speed a little past the join (a caller
// lowers a cap near a lower one, fastest_program.hpp), and it never exceeds the larger cap.
TEST(TimeOptimalChain, EachPiecesFeedCapHoldsAndIsReached) {
  const Machine m;
  const Pose a(1.0, -0.55, 0.0), b(1.2, -0.55, 0.0), c(1.35, -0.55, 0.0);
  const std::vector<Segment> chain = {line_segment(a, b, 1.0), line_segment(b, c, 1.0)};
  const std::vector<FeedCap> caps = {{0.3, FeedCap{}.turn_rate}, {0.2, FeedCap{}.turn_rate}};
  const FeedPlan plan = plan_time_optimal_chain(m, chain, caps);
  const std::vector<Segment> motion = chain_feed_segments(chain, plan, 0.02);
  double peak[2] = {0.0, 0.0};
  for (const Segment& seg : motion) {
    const int piece = seg.start.x() < b.x() - 1e-12 ? 0 : 1;
    for (int i = 0; i <= 10; ++i)
      peak[piece] =
          std::max(peak[piece], sample(seg, seg.duration * i / 10.0).velocity.head<2>().norm());
  }
  std::printf("smoothed peaks %.4f m/s (cap 0.3), %.4f m/s (cap 0.2)\n", peak[0], peak[1]);
  EXPECT_LE(peak[0], 0.3 * (1.0 + 1e-4));  // the quintic between knots: a hair
  EXPECT_GE(peak[0], 0.3 * 0.99);
  EXPECT_LE(peak[1], 0.3 * (1.0 + 1e-4));
  const double width[2] = {plan.segment_ends[0], 1.0 - plan.segment_ends[0]};
  double planned[2] = {0.0, 0.0};
  for (const FeedSample& p : plan.points) {
    const int piece = p.s < plan.segment_ends[0] ? 0 : 1;
    // ṡ · dx/ds: the piece's length over its share of s.
    const double speed =
        p.rate * path_length(chain[static_cast<std::size_t>(piece)]) / width[piece];
    planned[piece] = std::max(planned[piece], speed);
  }
  std::printf("planned peaks %.4f m/s, %.4f m/s\n", planned[0], planned[1]);
  EXPECT_LE(planned[0], 0.3 * (1.0 + 1e-9));
  EXPECT_GE(planned[0], 0.3 * (1.0 - 1e-6));
  EXPECT_LE(planned[1], 0.2 * (1.0 + 1e-9));  // the join's two points share ṡ: 0.2 by then
  EXPECT_GE(planned[1], 0.2 * (1.0 - 1e-6));
  FeedLimit seen = FeedLimit::none;
  for (const FeedSample& p : plan.points)
    if (p.limit == FeedLimit::programmed_feed) seen = p.limit;
  EXPECT_EQ(seen, FeedLimit::programmed_feed);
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
