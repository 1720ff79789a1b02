// The plan check: the paper's move is accepted, and each kind of impossible motion is refused
// at the first place it goes wrong, with the reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "archi/model/workspace.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

const Pose kPaperFrom = kPaperMoveStart;
const Pose kPaperTo = kPaperMoveEnd;

ControlSettings with_strategy(Strategy s) {
  ControlSettings c;
  c.strategy = s;
  return c;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(PlanCheck, AcceptsThePapersMoveUnderEveryStrategy) {
  const Machine m;
  const Segment move = line_segment(kPaperFrom, kPaperTo, 0.4);
  for (int s = 0; s < kStrategies; ++s) {
    const PlanVerdict v = check_plan(m, with_strategy(static_cast<Strategy>(s)), move);
    EXPECT_TRUE(v.ok) << v.reason;
    EXPECT_EQ(v.code, PlanRefusal::none);
    // The paper: drives above 2 m/s; the model's forces around a hundred newtons.
    EXPECT_GT(v.peak_drive_speed, 2.0);
    EXPECT_LT(v.peak_drive_speed, m.limits.drive_speed);
    EXPECT_GT(v.peak_drive_force, 50.0);
    EXPECT_LT(v.peak_drive_force, 200.0);
  }
}

TEST(PlanCheck, FromAStartTimeChecksOnlyTheRestOfTheFirstSegment) {
  // What a strategy change mid-motion asks for: the part already run is not checked again.
  Machine m;
  const ControlSettings euclidean = with_strategy(Strategy::min_euclidean);
  const Segment move = line_segment(kPaperFrom, kPaperTo, 0.4);
  const PlanVerdict whole = check_plan(m, euclidean, move);
  PlanCheckOptions rest;
  rest.start_time = 0.36;
  const PlanVerdict tail = check_plan(m, euclidean, move, rest);
  ASSERT_TRUE(whole.ok && tail.ok);
  const double whole_need = std::max(whole.peak_drive_force, whole.peak_ramp_force);
  const double tail_need = std::max(tail.peak_drive_force, tail.peak_ramp_force);
  ASSERT_LT(tail_need, 0.9 * whole_need) << "the end of the move needs as much as its whole";
  m.limits.drive_force = 0.5 * (whole_need + tail_need);
  const PlanVerdict refused = check_plan(m, euclidean, move);
  EXPECT_FALSE(refused.ok);
  EXPECT_EQ(refused.code, PlanRefusal::drive_force);
  EXPECT_GE(refused.drive, 0);
  EXPECT_GT(refused.demand, m.limits.drive_force);
  const PlanVerdict accepted = check_plan(m, euclidean, move, rest);
  EXPECT_TRUE(accepted.ok) << accepted.reason;
  // A start time past the end checks the end point only.
  rest.start_time = 1.0;
  EXPECT_TRUE(check_plan(m, euclidean, move, rest).ok);
}

TEST(PlanCheck, RefusesATargetOutsideTheWorkspaceWhereItLeavesIt) {
  const Machine m;
  const ControlSettings c;
  const Segment move = line_segment(kPaperFrom, Pose(1.9, -0.5, 0.0), 0.8);
  const PlanVerdict v = check_plan(m, c, move);
  ASSERT_FALSE(v.ok);
  EXPECT_EQ(v.code, PlanRefusal::workspace);
  EXPECT_EQ(v.segment, 0);
  EXPECT_TRUE(contains(v.reason, "stroke")) << v.reason;
  EXPECT_TRUE(contains(v.reason, "mm")) << v.reason;
  // The first place outside: the setpoint there is outside, one step earlier it is inside.
  EXPECT_FALSE(check_workspace(m, v.pose).ok());
  EXPECT_TRUE(check_workspace(m, sample(move, v.time - 0.0005).pose).ok());
  EXPECT_GT(v.time, 0.1);
}

TEST(PlanCheck, RefusesAMoveTooFastForTheDrivesAndSaysHowLongItMustTake) {
  const Machine m;
  const ControlSettings c;
  const PlanVerdict v = check_plan(m, c, line_segment(kPaperFrom, kPaperTo, 0.3));
  ASSERT_FALSE(v.ok);
  EXPECT_EQ(v.code, PlanRefusal::drive_speed);
  EXPECT_TRUE(contains(v.reason, "m/s")) << v.reason;
  // The duration it suggests is enough, and not much more than enough.
  const auto at = v.reason.find("at least ");
  ASSERT_NE(at, std::string::npos) << v.reason;
  const double suggested = std::stod(v.reason.substr(at + 9));
  EXPECT_TRUE(check_plan(m, c, line_segment(kPaperFrom, kPaperTo, suggested)).ok);
  EXPECT_FALSE(check_plan(m, c, line_segment(kPaperFrom, kPaperTo, suggested - 0.005)).ok);
}

TEST(PlanCheck, TheHighestCheckedFeedPassesAndTheNextStepDoesNot) {
  const Machine m;
  for (int s = 0; s < kStrategies; ++s) {
    const ControlSettings c = with_strategy(static_cast<Strategy>(s));
    std::vector<double> granted;
    for (const double duration : {0.4, 0.45, 0.5, 0.55, 0.6, 0.8, 1.2}) {
      const Segment move = line_segment(kPaperFrom, kPaperTo, duration);
      const std::span<const Segment> motion(&move, 1);
      const PlanVerdict at_one = check_plan(m, c, motion);
      ASSERT_TRUE(at_one.ok) << at_one.reason;
      PlanCheckOptions search;
      search.highest_feed = kMaxFeedOverride;
      const PlanVerdict searched = check_plan(m, c, motion, search);
      ASSERT_TRUE(searched.ok) << searched.reason;
      EXPECT_EQ(searched.peak_drive_force, at_one.peak_drive_force) << "the same check at 100 %";
      const double f = searched.feed_limit;
      granted.push_back(f);
      ASSERT_GE(f, 1.0);
      ASSERT_LE(f, kMaxFeedOverride);
      PlanCheckOptions at;
      at.feed_limit = f;
      EXPECT_TRUE(check_plan(m, c, motion, at).ok) << duration << " s at " << f;
      if (f < kMaxFeedOverride) {
        at.feed_limit = f + kFeedLimitStep;
        EXPECT_FALSE(check_plan(m, c, motion, at).ok) << duration << " s at " << f + kFeedLimitStep;
      }
      // Speeds scale with the feed: no more than the drive speed limit allows.
      EXPECT_LE(f * at_one.peak_drive_speed, m.limits.drive_speed * (1 + 1e-9));
      // Running at f steadily is the same path in duration / f, which the check at 100 %
      // must accept.
      const PlanVerdict faster = check_plan(m, c, line_segment(kPaperFrom, kPaperTo, duration / f));
      EXPECT_TRUE(faster.ok) << duration << " s at " << f << ": " << faster.reason;
    }
    // From at the limit to well within it, and more time never grants less.
    EXPECT_EQ(granted.front(), 1.0);
    EXPECT_EQ(granted.back(), kMaxFeedOverride);
    EXPECT_TRUE(std::is_sorted(granted.begin(), granted.end()));
    EXPECT_GT(std::count_if(granted.begin(), granted.end(),
                            [](double f) { return f > 1.0 && f < kMaxFeedOverride; }),
              0);
  }
}

TEST(PlanCheck, RefusesTooMuchForceAndPrefersTheInfinityStrategy) {
  // The paper's point: with weaker drives the Euclidean distribution cannot do the move while
  // the minimum infinity norm can, at the programmed feed (~108 N against ~92 N) and under
  // any stop or feed change along it. The limit: halfway between what each needs.
  Machine m;
  const Segment move = line_segment(kPaperFrom, kPaperTo, 0.4);
  const PlanVerdict e750 = check_plan(m, with_strategy(Strategy::min_euclidean), move);
  const PlanVerdict i750 = check_plan(m, with_strategy(Strategy::min_infinity), move);
  ASSERT_TRUE(e750.ok && i750.ok);
  const double needs_euclidean = std::max(e750.peak_drive_force, e750.peak_ramp_force);
  const double needs_infinity = std::max(i750.peak_drive_force, i750.peak_ramp_force);
  std::printf(
      "[measured] paper's move: Euclidean %.1f N (%.1f N under a feed change), infinity %.1f N "
      "(%.1f N)\n",
      e750.peak_drive_force, e750.peak_ramp_force, i750.peak_drive_force, i750.peak_ramp_force);
  ASSERT_LT(needs_infinity, 0.95 * needs_euclidean);
  m.limits.drive_force = 0.5 * (needs_infinity + needs_euclidean);
  const PlanVerdict euclidean = check_plan(m, with_strategy(Strategy::min_euclidean), move);
  ASSERT_FALSE(euclidean.ok);
  EXPECT_EQ(euclidean.code, PlanRefusal::drive_force);
  EXPECT_TRUE(contains(euclidean.reason, "infinity strategy would need")) << euclidean.reason;
  const PlanVerdict infinity = check_plan(m, with_strategy(Strategy::min_infinity), move);
  EXPECT_TRUE(infinity.ok) << infinity.reason;
  // Weaker still: no strategy can.
  m.limits.drive_force = 0.9 * i750.peak_drive_force;
  const PlanVerdict none = check_plan(m, with_strategy(Strategy::min_infinity), move);
  ASSERT_FALSE(none.ok);
  EXPECT_EQ(none.code, PlanRefusal::drive_force);
  EXPECT_TRUE(contains(none.reason, "no strategy")) << none.reason;
}

TEST(PlanCheck, ChecksAChainAsOneMotion) {
  const Machine m;
  const ControlSettings c;
  const std::vector<Segment> good = {line_segment(kPaperFrom, kPaperTo, 0.4),
                                     line_segment(kPaperTo, kPaperFrom, 0.5, Profile::quintic)};
  EXPECT_TRUE(check_plan(m, c, good).ok);
  // The second segment leaves the workspace: the time counts from the start of the chain.
  const std::vector<Segment> out = {line_segment(kPaperFrom, kPaperTo, 0.4),
                                    line_segment(kPaperTo, Pose(1.35, -0.2, 0.0), 0.5)};
  const PlanVerdict v = check_plan(m, c, out);
  ASSERT_FALSE(v.ok);
  EXPECT_EQ(v.segment, 1);
  EXPECT_GT(v.time, 0.4);
  EXPECT_TRUE(contains(v.reason, "segment 2")) << v.reason;
  // Segments that do not join.
  const std::vector<Segment> gap = {line_segment(kPaperFrom, kPaperTo, 0.4),
                                    line_segment(kPaperTo + Pose(0.01, 0, 0), kPaperFrom, 0.5)};
  EXPECT_EQ(check_plan(m, c, gap).code, PlanRefusal::discontinuous);
}

/// Two path-law lines through the paper's start and end, joined at full speed: v at the join,
/// θ turning 0.1 rad on each, both at rest at the far ends. The first's θ slope at its end is
/// `slope_out`, the second's at its start `slope_in` (rad per unit of s).
std::vector<Segment> turning_pair(double slope_out, double slope_in) {
  const Pose middle = 0.5 * (kPaperFrom + kPaperTo);
  Pose a = kPaperFrom, b = middle, c = kPaperTo;
  a.z() = 0.0;
  b.z() = 0.1;
  c.z() = 0.2;
  Segment first = line_segment(a, b, 0.4, Profile::path);
  Segment second = line_segment(b, c, 0.4, Profile::path);
  first.law = {0.0, 0.0, 1.5, 0.0};  // the same ds/dτ on both: same length and duration
  second.law = {1.5, 0.0, 0.0, 0.0};
  first.theta = {0.0, slope_out - 0.1};
  second.theta = {slope_in - 0.1, 0.0};
  return {first, second};
}

TEST(PlanCheck, SeesThetasRateAtAJoinThroughItsLaw) {
  const Machine m;
  const ControlSettings c;
  const PlanVerdict same = check_plan(m, c, turning_pair(0.2, 0.2));
  EXPECT_TRUE(same.ok) << same.reason;
  // Both segments' θ linear but the first bent to end at twice the rate the second starts
  // at: the positions join, θ's rate steps by 0.1 rad · 1.5 / 0.4 s = 0.375 rad/s.
  const PlanVerdict step = check_plan(m, c, turning_pair(0.2, 0.1));
  EXPECT_EQ(step.code, PlanRefusal::discontinuous) << step.reason;
  EXPECT_EQ(step.segment, 1);
}

TEST(PlanCheck, RefusesAThetaLawThatIsNotFinite) {
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    std::vector<Segment> pair = turning_pair(0.2, 0.2);
    pair[1].theta.bend_out = bad;
    const PlanVerdict v = check_plan(Machine{}, ControlSettings{}, pair);
    EXPECT_EQ(v.code, PlanRefusal::invalid_segment);
    EXPECT_EQ(v.segment, 1);
    EXPECT_TRUE(contains(v.reason, "θ law")) << v.reason;
  }
}

TEST(PlanCheck, RefusesASegmentBuiltByHandWithoutADuration) {
  Segment s;
  s.start = kPaperFrom;
  s.end = kPaperTo;
  s.duration = 0.0;
  const PlanVerdict v = check_plan(Machine{}, ControlSettings{}, s);
  EXPECT_EQ(v.code, PlanRefusal::invalid_segment);
  EXPECT_TRUE(contains(v.reason, "duration")) << v.reason;
}

}  // namespace
}  // namespace archi
