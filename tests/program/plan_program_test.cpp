// Planning: segment geometry checked against hand-computed references and against numerical
// samples of the path (segment_geometry.hpp), durations against the feed, chaining, and the
// errors that depend on where the nacelle starts.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "archi/program/plan_program.hpp"
#include "segment_geometry.hpp"

namespace archi {
namespace {

constexpr double kExact = 1e-12;  // m, rad: what only rounding separates
constexpr int kSamples = 4000;

Pose mm_deg(double x_mm, double y_mm, double c_deg) {
  return Pose(x_mm / 1000.0, y_mm / 1000.0, radians(c_deg));
}

/// The exact-stop planning (G61) these tests measure durations and peaks in; the continuous
/// path (G64) has its own tests (continuous_path_test.cpp).
ProgramPlanning exact_stop() {
  ProgramPlanning o;
  o.path.blend = false;
  return o;
}

PlannedMotion plan_ok(std::string_view text, const Pose& start = Pose::Zero(),
                      const ProgramPlanning& options = exact_stop()) {
  const PlannedProgram planned = plan_program(parse_program(text), start, options);
  EXPECT_TRUE(planned.ok()) << (planned.ok() ? "" : to_string(planned.error())) << "\n" << text;
  return planned.ok() ? planned.value() : PlannedMotion{};
}

ProgramError plan_error(std::string_view text, const Pose& start = Pose::Zero(),
                        const ProgramPlanning& options = exact_stop()) {
  const ParsedProgram parsed = parse_program(text);
  EXPECT_TRUE(parsed.ok()) << (parsed.ok() ? "" : to_string(parsed.error()));
  if (!parsed) return parsed.error();
  const PlannedProgram planned = plan_program(parsed.value(), start, options);
  EXPECT_FALSE(planned.ok()) << "planned without error:\n" << text;
  return planned.ok() ? ProgramError{} : planned.error();
}

void expect_pose(const Pose& actual, const Pose& expected, double tolerance = kExact) {
  EXPECT_NEAR(actual.x(), expected.x(), tolerance);
  EXPECT_NEAR(actual.y(), expected.y(), tolerance);
  EXPECT_NEAR(actual.z(), expected.z(), tolerance);
}

void expect_chained(const PlannedMotion& m, const Pose& start) {
  Pose at = start;
  for (std::size_t i = 0; i < m.segments.size(); ++i) {
    SCOPED_TRACE("segment " + std::to_string(i));
    EXPECT_EQ(m.segments[i].start, at) << "must start exactly where the previous one ended";
    EXPECT_GT(m.segments[i].duration, 0.0);
    at = m.segments[i].end;
  }
  EXPECT_EQ(m.end, at);
}

/// Every sampled point of an arc at `radius` from `centre` (m).
void expect_on_circle(const Segment& s, const Eigen::Vector2d& centre, double radius) {
  double worst = 0.0;
  for (const Pose& p : test::sample(s, kSamples))
    worst = std::max(worst, std::abs((p.head<2>() - centre).norm() - radius));
  EXPECT_LT(worst, 1e-12) << "largest distance off the circle (m)";
}

/// The feed a segment realises (mm/min): sampled path length over its duration, times the
/// profile's peak-to-average ratio.
double realised_feed_mm_per_min(const Segment& s, double k = 1.5) {
  return k * test::sampled_length(s, kSamples) / s.duration * 60000.0;
}

// ---------------------------------------------------------------------------------------------
// Straight moves and durations

TEST(PlanProgram, LineDurationFollowsThePeakFeed) {
  const PlannedMotion m = plan_ok("G1 X100 F6000\nM2\n");
  ASSERT_EQ(m.segments.size(), 1u);
  const Segment& s = m.segments[0];
  EXPECT_EQ(s.kind, SegmentKind::line);
  EXPECT_EQ(s.profile, Profile::sine_ramp);
  EXPECT_EQ(s.source_line, 1);
  expect_pose(s.end, mm_deg(100, 0, 0));
  // 100 mm at a peak of 6000 mm/min = 100 mm/s: average 66.7 mm/s, 1.5 s.
  EXPECT_NEAR(s.duration, 1.5, 1e-12);
  EXPECT_NEAR(realised_feed_mm_per_min(s), 6000.0, 1e-6);
  EXPECT_NEAR(m.duration(), 1.5, 1e-12);
}

TEST(PlanProgram, RotationFollowsTheXYMove) {
  const PlannedMotion m = plan_ok("G1 X30 Y40 C90 F3000\nM2\n");
  ASSERT_EQ(m.segments.size(), 1u);
  expect_pose(m.segments[0].end, mm_deg(30, 40, 90));
  EXPECT_NEAR(m.segments[0].duration, 1.5 * 50.0 / 50.0, 1e-12) << "50 mm at 50 mm/s peak";
}

TEST(PlanProgram, RotationAloneReadsFeedAsDegreesPerMinute) {
  const PlannedMotion m = plan_ok("G1 C90 F5400\nM2\n");  // 90 °/s peak
  ASSERT_EQ(m.segments.size(), 1u);
  expect_pose(m.segments[0].end, mm_deg(0, 0, 90));
  EXPECT_NEAR(m.segments[0].duration, 1.5, 1e-12);
}

TEST(PlanProgram, RapidsUseTheRapidSpeedAndTurnRate) {
  ProgramPlanning options = exact_stop();
  const PlannedMotion m = plan_ok("G0 X200\nG0 C360\nG0 X210 C720\nM2\n", Pose::Zero(), options);
  ASSERT_EQ(m.segments.size(), 3u);
  EXPECT_NEAR(m.segments[0].duration, 1.5 * 0.2 / 0.5, 1e-12);
  EXPECT_NEAR(m.segments[1].duration, 1.5 * 2 * kPi / (2 * kPi), 1e-12);
  EXPECT_NEAR(m.segments[2].duration, 1.5, 1e-12) << "the turn is slower than the 10 mm";
  options.rapid_speed = 0.1;
  options.rapid_turn_rate = kPi;
  const PlannedMotion slow = plan_ok("G0 X200\nG0 C360\nM2\n", Pose::Zero(), options);
  EXPECT_NEAR(slow.segments[0].duration, 3.0, 1e-12);
  EXPECT_NEAR(slow.segments[1].duration, 3.0, 1e-12);
}

TEST(PlanProgram, CIsAbsoluteAndUnlimited) {
  const PlannedMotion m = plan_ok("G0 C720\nG0 C-90\nM2\n", mm_deg(0, 0, 10));
  ASSERT_EQ(m.segments.size(), 2u);
  EXPECT_NEAR(m.segments[0].end.z(), 4 * kPi, kExact) << "two turns, not wrapped";
  EXPECT_NEAR(m.segments[1].end.z(), -kPi / 2, kExact) << "back two and a quarter turns";
  expect_chained(m, mm_deg(0, 0, 10));
}

TEST(PlanProgram, AbsoluteAndIncremental) {
  const Pose start(1.0, -0.5, 10.0);
  const PlannedMotion m =
      plan_ok("G91 G1 X10 Y-5 C45 F600\nX10 Y-5 C45\nG90 X0 Y0 C0\nG91 C400\nM2\n", start);
  ASSERT_EQ(m.segments.size(), 4u);
  const Pose step(0.010, -0.005, kPi / 4);
  expect_pose(m.segments[0].end, start + step);
  expect_pose(m.segments[1].end, start + 2 * step);
  expect_pose(m.segments[2].end, Pose::Zero());
  expect_pose(m.segments[3].end, mm_deg(0, 0, 400));
  expect_chained(m, start);
}

TEST(PlanProgram, WordsLeftOutKeepTheirValue) {
  const Pose start(0.2, -0.3, 1.0);
  const PlannedMotion m = plan_ok("G1 X10 F600\nY-20\nM2\n", start);
  ASSERT_EQ(m.segments.size(), 2u);
  expect_pose(m.segments[0].end, Pose(0.010, -0.3, 1.0));
  expect_pose(m.segments[1].end, Pose(0.010, -0.020, 1.0));
}

TEST(PlanProgram, ZeroLengthMovesAddNothingButRotationsDo) {
  const PlannedMotion m = plan_ok("G1 X0 F100\nG1 X0 C0\nG0 Y0\nG1 C10\nM2\n");
  ASSERT_EQ(m.segments.size(), 1u);
  EXPECT_EQ(m.segments[0].source_line, 4);
  expect_pose(m.segments[0].end, mm_deg(0, 0, 10));
}

TEST(PlanProgram, DwellIsAZeroLengthLine) {
  const PlannedMotion m = plan_ok("G0 X10\nG4 P0.75\nG4 P0\nG0 X0\nM2\n");
  ASSERT_EQ(m.segments.size(), 3u) << "P0 adds nothing";
  const Segment& dwell = m.segments[1];
  EXPECT_EQ(dwell.kind, SegmentKind::line);
  EXPECT_EQ(dwell.start, dwell.end);
  expect_pose(dwell.start, mm_deg(10, 0, 0));
  EXPECT_DOUBLE_EQ(dwell.duration, 0.75);
  EXPECT_EQ(dwell.source_line, 2);
  EXPECT_EQ(m.segments[2].source_line, 4);
}

TEST(PlanProgram, FeedOverrideScalesFeedMovesOnly) {
  const char* program = "G0 X50\nG1 X100 F600\nG2 X120 I10 C90\nG4 P1\nG1 C0\nM2\n";
  ProgramPlanning fast = exact_stop();
  fast.feed_override = 2.0;
  const PlannedMotion normal = plan_ok(program);
  const PlannedMotion doubled = plan_ok(program, Pose::Zero(), fast);
  ASSERT_EQ(normal.segments.size(), 5u);
  ASSERT_EQ(doubled.segments.size(), 5u);
  EXPECT_DOUBLE_EQ(doubled.segments[0].duration, normal.segments[0].duration) << "rapid";
  EXPECT_NEAR(doubled.segments[1].duration, normal.segments[1].duration / 2, 1e-12) << "G1";
  EXPECT_NEAR(doubled.segments[2].duration, normal.segments[2].duration / 2, 1e-12) << "G2";
  EXPECT_DOUBLE_EQ(doubled.segments[3].duration, normal.segments[3].duration) << "dwell";
  EXPECT_NEAR(doubled.segments[4].duration, normal.segments[4].duration / 2, 1e-12) << "turn";
  EXPECT_NEAR(normal.segments[1].duration, 1.5 * 50.0 / 10.0, 1e-12);
}

TEST(PlanProgram, QuinticProfileHasItsOwnPeakRatio) {
  ProgramPlanning quintic = exact_stop();
  quintic.profile = Profile::quintic;
  const PlannedMotion m = plan_ok("G1 X100 F6000\nM2\n", Pose::Zero(), quintic);
  EXPECT_EQ(m.segments[0].profile, Profile::quintic);
  EXPECT_NEAR(m.segments[0].duration, 1.875, 1e-12);
  // The quintic's peak ratio, numerically: max of s'(τ) = 30τ² − 60τ³ + 30τ⁴ over [0, 1].
  double peak = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    const double t = i / 1000.0;
    peak = std::max(peak, 30 * t * t - 60 * t * t * t + 30 * t * t * t * t);
  }
  EXPECT_NEAR(peak_to_average_speed(Profile::quintic), peak, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Arcs

TEST(PlanProgram, ArcFromCentreOffsetsClockwiseAndCounterClockwise) {
  const PlannedMotion cw = plan_ok("G2 X20 Y0 I10 J0 F600\nM2\n");
  const PlannedMotion ccw = plan_ok("G3 X20 Y0 I10 J0 F600\nM2\n");
  ASSERT_EQ(cw.segments.size(), 1u);
  ASSERT_EQ(ccw.segments.size(), 1u);
  for (const Segment* s : {&cw.segments[0], &ccw.segments[0]}) {
    EXPECT_EQ(s->kind, SegmentKind::arc);
    EXPECT_NEAR(s->center.x(), 0.010, kExact);
    EXPECT_NEAR(s->center.y(), 0.0, kExact);
    expect_on_circle(*s, Eigen::Vector2d(0.010, 0.0), 0.010);
    // Half a circle of 10 mm at 600 mm/min (10 mm/s peak): 1.5 · 31.416 mm / 10 mm/s.
    EXPECT_NEAR(s->duration, 1.5 * kPi, 1e-12);
    EXPECT_NEAR(realised_feed_mm_per_min(*s), 600.0, 1e-3);
  }
  EXPECT_EQ(cw.segments[0].direction, -1);
  EXPECT_EQ(ccw.segments[0].direction, 1);
  // Clockwise from (0, 0) about (10, 0) goes over the top, counter-clockwise under.
  expect_pose(test::point_at(cw.segments[0], 0.5), mm_deg(10, 10, 0), 1e-12);
  expect_pose(test::point_at(ccw.segments[0], 0.5), mm_deg(10, -10, 0), 1e-12);
}

TEST(PlanProgram, ArcCentreIsRelativeToTheStartEvenInAbsoluteMode) {
  const Pose start = mm_deg(1150, -550, 0);
  const PlannedMotion m = plan_ok("G90 G3 X1150 Y-500 I0 J25 F600\nM2\n", start);
  ASSERT_EQ(m.segments.size(), 1u);
  EXPECT_NEAR(m.segments[0].center.x(), 1.150, kExact);
  EXPECT_NEAR(m.segments[0].center.y(), -0.525, kExact);
  expect_pose(test::point_at(m.segments[0], 0.5), mm_deg(1175, -525, 0), 1e-12);  // CCW from below
}

TEST(PlanProgram, ArcFromRadiusTakesTheShortOrTheLongWay) {
  struct Expect {
    const char* program;
    int direction;
    double centre_y_mm;
    double middle_y_mm;  // at x = 10 mm, half-way along the arc
    double sweep_deg;
  };
  const double h = std::sqrt(400.0 - 100.0);  // centre's distance from the chord, 17.32 mm
  const Expect cases[] = {
      {"G2 X20 Y0 R20 F600\nM2\n", -1, -h, 20.0 - h, 60.0},
      {"G2 X20 Y0 R-20 F600\nM2\n", -1, h, h + 20.0, 300.0},
      {"G3 X20 Y0 R20 F600\nM2\n", 1, h, h - 20.0, 60.0},
      {"G3 X20 Y0 R-20 F600\nM2\n", 1, -h, -h - 20.0, 300.0},
  };
  for (const Expect& e : cases) {
    SCOPED_TRACE(e.program);
    const PlannedMotion m = plan_ok(e.program);
    ASSERT_EQ(m.segments.size(), 1u);
    const Segment& s = m.segments[0];
    EXPECT_EQ(s.direction, e.direction);
    EXPECT_NEAR(s.center.x(), 0.010, 1e-12);
    EXPECT_NEAR(s.center.y(), e.centre_y_mm / 1000.0, 1e-12);
    expect_on_circle(s, s.center, 0.020);
    expect_pose(test::point_at(s, 0.5), mm_deg(10, e.middle_y_mm, 0), 1e-12);
    const double length_mm = radians(e.sweep_deg) * 20.0;
    EXPECT_NEAR(test::sampled_length(s, kSamples) * 1000.0, length_mm, 1e-3);
    EXPECT_NEAR(s.duration, 1.5 * length_mm / 10.0, 1e-9);
  }
}

TEST(PlanProgram, SemicircleByRadius) {
  const PlannedMotion m = plan_ok("G3 X20 R10 F600\nM2\n");
  ASSERT_EQ(m.segments.size(), 1u);
  EXPECT_NEAR(m.segments[0].center.x(), 0.010, 1e-12);
  EXPECT_NEAR(m.segments[0].center.y(), 0.0, 1e-12);
  expect_pose(test::point_at(m.segments[0], 0.5), mm_deg(10, -10, 0), 1e-12);
}

TEST(PlanProgram, FullCircleWithCentreOffsets) {
  for (const char* program :
       {"G3 X0 Y0 I10 J0 F600\nM2\n", "G91 G2 X0 Y0 I10 F600\nM2\n", "G2 X0 I10 C360 F600\nM2\n"}) {
    SCOPED_TRACE(program);
    const PlannedMotion m = plan_ok(program);
    ASSERT_EQ(m.segments.size(), 1u);
    const Segment& s = m.segments[0];
    EXPECT_EQ(s.kind, SegmentKind::arc);
    EXPECT_EQ(s.end.head<2>(), s.start.head<2>()) << "a full circle ends exactly on its start";
    expect_on_circle(s, Eigen::Vector2d(0.010, 0.0), 0.010);
    expect_pose(test::point_at(s, 0.5).cwiseProduct(Pose(1, 1, 0)), mm_deg(20, 0, 0), 1e-12);
    EXPECT_NEAR(test::sampled_length(s, kSamples), 2 * kPi * 0.010, 1e-8);
    EXPECT_NEAR(s.duration, 1.5 * 2 * kPi * 10.0 / 10.0, 1e-12);
  }
}

TEST(PlanProgram, ArcRadiiMayDifferWithinTheTolerance) {
  // 0.008 mm apart on a 20 mm radius: under 0.01 mm and under 0.1 % (0.02 mm).
  const PlannedMotion m = plan_ok("G2 X40 Y0 I20.004 F600\nM2\n");
  ASSERT_EQ(m.segments.size(), 1u);
  EXPECT_EQ(m.segments[0].end.head<2>(), Eigen::Vector2d(0.040, 0.0)) << "ends as programmed";
  // 0.004 mm apart on a 5 mm radius: under 0.1 % (0.005 mm).
  EXPECT_EQ(plan_ok("G2 X10 Y0 I5.002 F600\nM2\n").segments.size(), 1u);
}

TEST(PlanProgram, ArcRadiiThatDisagreeAreRefusedWithBoth) {
  // 0.012 mm apart: over 0.01 mm.
  const ProgramError e = plan_error("G1 X0 Y0 F100\nG2 X40 Y0 I20.006 J0\nM2\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 11);
  EXPECT_NE(e.message.find("20.006 mm at its start"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("19.994 mm at its end"), std::string::npos) << e.message;
  // 0.006 mm apart on a 5 mm radius: under 0.01 mm but over 0.1 %.
  const ProgramError small = plan_error("G2 X10 Y0 I5.003 F600\nM2\n");
  EXPECT_EQ(small.line, 1);
  EXPECT_NE(small.message.find("5.003 mm"), std::string::npos) << small.message;
  EXPECT_NE(small.message.find("4.997 mm"), std::string::npos) << small.message;
  // 0.08 mm apart on a 100 mm radius: under 0.1 % but over 0.01 mm.
  EXPECT_EQ(plan_error("G2 X200 Y0 I100.04 F600\nM2\n").line, 1);
  const ProgramError far = plan_error("G3 X10 Y10 J4 F600\nM2\n");
  EXPECT_EQ(far.column, 12);
}

TEST(PlanProgram, RadiusTooSmallOrFullCircleByRadius) {
  const ProgramError small = plan_error("G2 X30 Y0 R10 F600\nM2\n");
  EXPECT_EQ(small.line, 1);
  EXPECT_EQ(small.column, 11);
  EXPECT_NE(small.message.find("at least 15.000 mm"), std::string::npos) << small.message;
  const ProgramError full = plan_error("G0 X5\nG2 X5 Y0 R10 F600\nM2\n");
  EXPECT_EQ(full.line, 2);
  EXPECT_NE(full.message.find("full circle"), std::string::npos) << full.message;
}

TEST(PlanProgram, ArcCarriesTheRotation) {
  const PlannedMotion m = plan_ok("G3 X20 Y0 R-10 C180 F600\nM2\n", mm_deg(0, 0, 90));
  ASSERT_EQ(m.segments.size(), 1u);
  EXPECT_NEAR(m.segments[0].start.z(), kPi / 2, kExact);
  EXPECT_NEAR(m.segments[0].end.z(), kPi, kExact);
}

// ---------------------------------------------------------------------------------------------
// Chaining, limits, options

TEST(PlanProgram, SegmentsChainExactlyFromTheStartPose) {
  const Pose start(1.1, -0.52, 7.5);
  const PlannedMotion m = plan_ok(
      "G0 X1150 Y-550\nG1 X1180.1234 F1200\nG91 G2 X-30.1234 Y0 R15.06170\nG4 P0.1\n"
      "G3 X0.1 Y0.1 I0.05 J0.05\nG1 C-3 X0.0000001\nG90 G0 X1100 Y-520 C0\nM2\n",
      start);
  ASSERT_EQ(m.segments.size(), 7u);
  expect_chained(m, start);
  expect_pose(m.end, mm_deg(1100, -520, 0));
  const int lines[] = {1, 2, 3, 4, 5, 6, 7};
  for (std::size_t i = 0; i < m.segments.size(); ++i)
    EXPECT_EQ(m.segments[i].source_line, lines[i]);
}

TEST(PlanProgram, IncrementalMovesBeyondTheLimitAreRefused) {
  const ProgramError e = plan_error("G91 G0 X1000000\nY5 X1\nM2\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 4);
  EXPECT_NE(e.message.find("beyond ±1000000 mm"), std::string::npos) << e.message;
}

TEST(PlanProgram, TooManySegments) {
  ProgramPlanning options = exact_stop();
  options.max_segments = 2;
  EXPECT_EQ(plan_ok("G0 X1\nG0 X2\nM2\n", Pose::Zero(), options).segments.size(), 2u);
  const ProgramError e = plan_error("G0 X1\nG0 X2\nN30 G0 X3\nM2\n", Pose::Zero(), options);
  EXPECT_EQ(e.line, 3);
  EXPECT_NE(e.message.find("more than 2 segments"), std::string::npos) << e.message;
}

TEST(PlanProgram, InvalidOptionsOrStartAreErrorsOnLineZero) {
  const ParsedProgram parsed = parse_program("G0 X1\nM2\n");
  ASSERT_TRUE(parsed.ok());
  auto expect_option_error = [&](const ProgramPlanning& o, const Pose& start, const char* says) {
    const PlannedProgram planned = plan_program(parsed, start, o);
    ASSERT_FALSE(planned.ok()) << says;
    EXPECT_EQ(planned.error().line, 0);
    EXPECT_NE(planned.error().message.find(says), std::string::npos) << planned.error().message;
  };
  ProgramPlanning o;
  o.rapid_speed = 0.0;
  expect_option_error(o, Pose::Zero(), "rapid speed");
  o = {};
  o.rapid_turn_rate = std::nan("");
  expect_option_error(o, Pose::Zero(), "rapid turn rate");
  o = {};
  o.feed_override = -1.0;
  expect_option_error(o, Pose::Zero(), "feed override");
  o = {};
  o.max_segments = 0;
  expect_option_error(o, Pose::Zero(), "segment limit");
  o = {};
  o.profile = static_cast<Profile>(7);
  expect_option_error(o, Pose::Zero(), "unknown profile");
  expect_option_error({}, Pose(0.0, std::nan(""), 0.0), "start pose");
}

TEST(PlanProgram, ParseErrorsPassThrough) {
  const PlannedProgram planned = plan_program(parse_program("G0 Z1\nM2\n"), Pose::Zero(), {});
  ASSERT_FALSE(planned.ok());
  EXPECT_EQ(planned.error().line, 1);
  EXPECT_EQ(planned.error().column, 4);
}

TEST(PlanProgram, HandMadeBlocksWithoutFeedAreRefused) {
  Program p;
  Block b;
  b.line = 1;
  b.column = 1;
  b.motion = Motion::linear;
  b.x_mm = Word{10.0, 4};
  p.blocks.push_back(b);
  const PlannedProgram planned = plan_program(p, Pose::Zero(), {});
  ASSERT_FALSE(planned.ok());
  EXPECT_NE(planned.error().message.find("needs a feed"), std::string::npos);
}

}  // namespace
}  // namespace archi
