// The continuous path (G64) against independent references: the path law's derivatives by
// finite differences; the blended setpoint's distance from the programmed polyline by brute
// force over every chord; the feed achieved, the velocity at every join, the accelerations
// and the plan check of the model on dense CAM-like contours. Each contour test prints what
// it measured ("[measured] ...").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/program/continuous_path.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/program/plan_within_limits.hpp"
#include "archi/trajectory/profile.hpp"
#include "archi/trajectory/sample.hpp"
#include "contour_program.hpp"

namespace archi {
namespace {

using test::contour;
using test::distance_to_polyline;
using test::program_of;

constexpr double kStep = 1.0e-4;  ///< s between the samples of a planned motion

struct Measured {
  double deviation = 0.0;        ///< m: largest distance of the setpoint from the polyline
  double slowest_inside = 1e9;   ///< m/s: lowest speed past the ramps at both ends
  double mean_speed = 0.0;       ///< m/s over that middle part
  double peak_acceleration = 0;  ///< m/s², |ẍ| in XY
  double peak_jump = 0.0;        ///< m/s: largest velocity difference across a join
  double duration = 0.0;         ///< s
};

/// Samples the feed moves of `m` (those after the rapid) against `points`; the middle part
/// leaves out the ramps at both ends (up to `feed` at the path acceleration, and the smoothing).
Measured measure(const PlannedMotion& m, const std::vector<Eigen::Vector2d>& points, double feed) {
  const PathSettings settings;
  const double ramp = feed / settings.acceleration + 2.0 * settings.smoothing_time;
  Measured out;
  std::vector<Segment> path;
  for (const Segment& s : m.segments)
    if (s.profile == Profile::path) path.push_back(s);
  EXPECT_FALSE(path.empty());
  for (std::size_t k = 1; k < path.size(); ++k) {
    const PoseRate end = sample(path[k - 1], path[k - 1].duration).velocity;
    const PoseRate start = sample(path[k], 0.0).velocity;
    out.peak_jump = std::max(out.peak_jump, (end - start).head<2>().norm());
  }
  double total = 0.0;
  for (const Segment& s : path) total += s.duration;
  out.duration = total;
  double t0 = 0.0, inside_time = 0.0, inside_distance = 0.0;
  for (const Segment& s : path) {
    for (double t = 0.0; t < s.duration; t += kStep) {
      const Setpoint sp = sample(s, t);
      out.deviation = std::max(out.deviation, distance_to_polyline(sp.pose.head<2>(), points));
      out.peak_acceleration = std::max(out.peak_acceleration, sp.acceleration.head<2>().norm());
      const double at = t0 + t;
      if (at > ramp && at < total - ramp) {
        const double v = sp.velocity.head<2>().norm();
        out.slowest_inside = std::min(out.slowest_inside, v);
        inside_distance += v * kStep;
        inside_time += kStep;
      }
    }
    t0 += s.duration;
  }
  out.mean_speed = inside_distance / inside_time;
  return out;
}

PlannedMotion plan(const std::string& text, const PathSettings& path = {}) {
  ProgramPlanning options;
  options.path = path;
  const PlannedProgram planned = plan_program(parse_program(text), Pose(1.15, -0.55, 0.0), options);
  EXPECT_TRUE(planned.ok()) << (planned.ok() ? "" : to_string(planned.error()));
  return planned.ok() ? planned.value() : PlannedMotion{};
}

TEST(PathLaw, DerivativesAreThoseOfItsPolynomialAndMeetItsEnds) {
  const PathLaw law{1.3, -0.4, 0.7, 2.1};
  const ProfilePoint start = evaluate(Profile::path, 0.0, law);
  const ProfilePoint end = evaluate(Profile::path, 1.0, law);
  EXPECT_NEAR(start.s, 0.0, 1e-12);
  EXPECT_NEAR(end.s, 1.0, 1e-12);
  EXPECT_NEAR(start.ds, law.rate_in, 1e-12);
  EXPECT_NEAR(start.dds, law.acceleration_in, 1e-12);
  EXPECT_NEAR(end.ds, law.rate_out, 1e-12);
  EXPECT_NEAR(end.dds, law.acceleration_out, 1e-12);
  constexpr double h = 1e-5;
  for (double tau = 0.05; tau < 1.0; tau += 0.05) {
    const ProfilePoint p = evaluate(Profile::path, tau, law);
    const ProfilePoint a = evaluate(Profile::path, tau - h, law);
    const ProfilePoint b = evaluate(Profile::path, tau + h, law);
    EXPECT_NEAR(p.ds, (b.s - a.s) / (2 * h), 1e-8) << tau;
    EXPECT_NEAR(p.dds, (b.ds - a.ds) / (2 * h), 1e-6) << tau;
  }
  // All zero: the quintic law.
  for (double tau = 0.0; tau <= 1.0; tau += 0.125)
    EXPECT_NEAR(evaluate(Profile::path, tau).s, evaluate(Profile::quintic, tau).s, 1e-12);
}

TEST(ContinuousPath, DenseCircleOfChordsHoldsTheFeedWithinTheTolerance) {
  const double feed = 6000.0;  // mm/min: 0.1 m/s
  const auto points = contour(50.0, 0.1, false);
  const PlannedMotion m = plan(program_of(points, feed, "G64 P0.02"));
  const Measured r = measure(m, points, feed / 60000.0);
  std::cout << "[measured] circle R50 mm of " << points.size() - 1 << " chords of 0.1 mm at F"
            << feed << ", G64 P0.02: " << m.segments.size() << " segments, largest deviation "
            << r.deviation * 1e3 << " mm, mean feed " << r.mean_speed / (feed / 60000.0) * 100
            << " % of F, slowest " << r.slowest_inside * 60000.0 << " mm/min, peak acceleration "
            << r.peak_acceleration << " m/s², largest velocity jump at a join " << r.peak_jump
            << " m/s, " << r.duration << " s\n";
  EXPECT_LE(r.deviation, 0.02e-3 + 1e-9);
  EXPECT_GE(r.mean_speed, 0.99 * feed / 60000.0) << "the feed held along a smooth contour";
  EXPECT_GE(r.slowest_inside, 0.95 * feed / 60000.0) << "no slowdown inside the contour";
  EXPECT_LE(r.peak_jump, 1e-5) << "a tenth of what the core's plan check allows";
  EXPECT_LE(r.peak_acceleration, std::sqrt(2.0) * PathSettings{}.acceleration * 1.001);
}

TEST(ContinuousPath, SquareCornersAreBlendedWithinPAndSlowOnlyThere) {
  const double feed = 6000.0;
  const auto points = contour(40.0, 0.2, true);
  for (const double p_mm : {0.01, 0.05}) {
    std::ostringstream mode;
    mode << "G64 P" << p_mm;
    const PlannedMotion m = plan(program_of(points, feed, mode.str()));
    const Measured r = measure(m, points, feed / 60000.0);
    std::cout << "[measured] square 80 mm of 0.2 mm chords at F" << feed << ", " << mode.str()
              << ": largest deviation " << r.deviation * 1e3 << " mm, mean feed "
              << r.mean_speed / (feed / 60000.0) * 100 << " % of F, slowest at a corner "
              << r.slowest_inside * 60000.0 << " mm/min, " << r.duration << " s\n";
    EXPECT_LE(r.deviation, p_mm * 1e-3 + 1e-9);
    EXPECT_GE(r.deviation, 0.5 * p_mm * 1e-3) << "the corner uses its tolerance";
    EXPECT_GT(r.slowest_inside, 0.0) << "the corners are passed without stopping";
    EXPECT_LE(r.peak_jump, 1e-5) << "a tenth of what the core's plan check allows";
  }
}

TEST(ContinuousPath, ExactStopStopsAtEveryMoveAndBlendingIsFaster) {
  const auto points = contour(40.0, 10.0, true);  // 8 moves of 10 mm a side
  const PlannedMotion blended = plan(program_of(points, 3000.0, "G64 P0.05"));
  const PlannedMotion stopped = plan(program_of(points, 3000.0, "G61"));
  int rests = 0;
  for (const Segment& s : stopped.segments)
    if (s.profile != Profile::path && sample(s, s.duration).velocity.norm() == 0.0) ++rests;
  EXPECT_EQ(rests, static_cast<int>(points.size())) << "the rapid and each of the moves";
  EXPECT_LT(blended.duration(), stopped.duration());
  std::cout << "[measured] square 80 mm of 10 mm moves at F3000: G61 " << stopped.duration()
            << " s, G64 P0.05 " << blended.duration() << " s\n";
}

TEST(ContinuousPath, TheModelAcceptsTheBlendedPath) {
  const MachineConfig config;
  const auto points = contour(50.0, 0.1, false);
  for (const double feed : {3000.0, 12000.0}) {
    const PlannedMotion m = plan(program_of(points, feed, "G64"));
    const PlanVerdict v = check_plan(config.machine, config.control, m.segments);
    EXPECT_TRUE(v.ok) << v.reason;
    std::cout << "[measured] circle R50 mm of 0.1 mm chords at F" << feed << ": plan check "
              << (v.ok ? "ok" : v.reason) << ", peak drive force " << v.peak_drive_force
              << " N, peak drive speed " << v.peak_drive_speed << " m/s\n";
  }
}

TEST(ContinuousPath, WhereTheDrivesCannotFollowTheFeedIsLoweredThereOnly) {
  // Drives limited to just under what the circle at F12000 needs at its fastest point.
  MachineConfig config;
  const auto points = contour(50.0, 0.1, false);
  const Program program = parse_program(program_of(points, 12000.0, "G64")).value();
  ProgramPlanning planning;
  const Pose start(1.15, -0.55, 0.0);
  const PlanVerdict full =
      check_plan(config.machine, config.control, plan_program(program, start, planning)->segments);
  ASSERT_TRUE(full.ok) << full.reason;
  // The rapid to the contour is the fastest motion: slow it so that the contour matters.
  planning.rapid_speed = 0.05;
  const PlanVerdict contour_only =
      check_plan(config.machine, config.control, plan_program(program, start, planning)->segments);
  config.machine.limits.drive_speed = 0.9 * contour_only.peak_drive_speed;
  const PlanVerdict refused =
      check_plan(config.machine, config.control, plan_program(program, start, planning)->segments);
  ASSERT_FALSE(refused.ok);
  ASSERT_EQ(refused.code, PlanRefusal::drive_speed) << refused.reason;

  const LimitedPlan limited =
      plan_within_limits(program, start, planning, config.machine, config.control);
  ASSERT_TRUE(limited.planned.ok());
  EXPECT_TRUE(limited.verdict.ok) << limited.verdict.reason;
  EXPECT_LE(limited.verdict.peak_drive_speed, config.machine.limits.drive_speed);
  const auto slowed = limited.planning.line_feed_scale.size();
  EXPECT_GT(slowed, 0u);
  EXPECT_LT(slowed, points.size() - 1) << "only the lines where the drives are too slow";
  EXPECT_GE(limited.verdict.peak_drive_speed, 0.9 * config.machine.limits.drive_speed)
      << "slowed no more than the drives need";
  const Measured r = measure(*limited.planned, points, 0.2);
  std::cout << "[measured] circle R50 mm at F12000 on drives limited to "
            << config.machine.limits.drive_speed << " m/s: " << limited.replans << " replans, "
            << slowed << " of " << points.size() - 1 << " lines slowed, peak drive speed "
            << limited.verdict.peak_drive_speed << " m/s, mean feed " << r.mean_speed / 0.2 * 100
            << " % of F, slowest " << r.slowest_inside / 0.2 * 100 << " %\n";
  EXPECT_LE(r.deviation, 0.02e-3 + 1e-9);
}

TEST(ContinuousPath, TheCoreRefusesAVelocityJumpAtAJoin) {
  const MachineConfig config;
  const auto points = contour(50.0, 0.1, false);
  PlannedMotion m = plan(program_of(points, 6000.0, "G64"));
  ASSERT_GT(m.segments.size(), 10u);
  m.segments[m.segments.size() / 2].law.rate_in *= 1.5;
  const PlanVerdict v = check_plan(config.machine, config.control, m.segments);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.code, PlanRefusal::discontinuous) << v.reason;
  EXPECT_NE(v.reason.find("keeps its velocity"), std::string::npos) << v.reason;
}

TEST(ContinuousPath, ConfiguredModeAppliesWithoutG61OrG64) {
  const auto points = contour(40.0, 10.0, true);
  PathSettings exact;
  exact.blend = false;
  const PlannedMotion stopped = plan(program_of(points, 3000.0, ""), exact);
  for (const Segment& s : stopped.segments) EXPECT_NE(s.profile, Profile::path);
  const PlannedMotion blended = plan(program_of(points, 3000.0, ""));
  EXPECT_TRUE(std::any_of(blended.segments.begin(), blended.segments.end(),
                          [](const Segment& s) { return s.profile == Profile::path; }));
}

}  // namespace
}  // namespace archi
