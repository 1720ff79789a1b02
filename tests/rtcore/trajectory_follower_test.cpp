// The trajectory follower alone, on a few line segments: it runs them at the feed, ramps the
// feed at the rate it is given, and a streamed program that runs dry holds at the end of its
// checked segments until a batch extends it.
#include "trajectory_follower.hpp"

#include <gtest/gtest.h>

#include <array>

#include "archi/trajectory/paper_move.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

constexpr double kDt = 0.0005;
constexpr double kRate = 10.0;  ///< 1/s: the feed's full ramp rate

struct TrajectoryFollowerTest : ::testing::Test {
  TrajectoryFollowerTest() {
    Pose at = kPaperMoveStart;
    for (Segment& s : segments) {
      const Pose next = at + Pose(0.01, 0.0, 0.0);
      s = line_segment(at, next, 0.1);
      at = next;
    }
  }
  SegmentWindow window() const { return SegmentWindow{segments.data(), 4}; }

  std::array<Segment, 4> segments{};
};

TEST_F(TrajectoryFollowerTest, AtFullFeedItRunsItsSegmentsAndEndsAtRestAtTheLast) {
  TrajectoryFollower f(window(), 2, false, 1.0, 1.0, false);
  Setpoint s;
  int ticks = 0;
  for (; ticks < 600 && !f.done(); ++ticks) {
    s = f.advance(kDt, kRate);
    if (ticks == 300) {
      EXPECT_EQ(f.index, 1);
    }
  }
  EXPECT_TRUE(f.done());
  EXPECT_NEAR(ticks, 400, 1) << "0.2 s of segments at feed 1";
  EXPECT_TRUE(s.pose.isApprox(segments[1].end, 1e-12));
  EXPECT_TRUE(s.velocity.isZero(0.0));
}

TEST_F(TrajectoryFollowerTest, TrajectoryTimeCarriesOverIntoTheNextSegment) {
  TrajectoryFollower f(window(), 3, false, 1.0, 1.0, false);
  f.advance(0.15, kRate);
  EXPECT_EQ(f.index, 1);
  EXPECT_NEAR(f.t, 0.05, 1e-12);
  f.advance(0.1, kRate);
  EXPECT_EQ(f.index, 2);
  EXPECT_NEAR(f.t, 0.05, 1e-12);
}

TEST_F(TrajectoryFollowerTest, TheFeedRampsToItsTargetAtTheGivenRate) {
  TrajectoryFollower f(window(), 2, false, 1.0, 1.0, false);
  f.feed_target = 0.5;
  f.advance(kDt, kRate);
  EXPECT_DOUBLE_EQ(f.feed, 1.0 - kRate * kDt);
  for (int i = 1; i < 99; ++i) f.advance(kDt, kRate);
  EXPECT_GT(f.feed, 0.5);
  f.advance(kDt, kRate);
  f.advance(kDt, kRate);
  EXPECT_DOUBLE_EQ(f.feed, 0.5) << "at the target after 0.05 s, and held there";
  const Setpoint s = f.advance(kDt, kRate);
  const Setpoint at_feed_1 = sample(segments[static_cast<std::size_t>(f.index)], f.t);
  EXPECT_TRUE(s.velocity.isApprox(0.5 * at_feed_1.velocity, 1e-12)) << "velocity scaled by feed";
}

TEST_F(TrajectoryFollowerTest, AStreamedProgramThatRunsDryHoldsAtTheEndOfItsCheckedSegments) {
  TrajectoryFollower f(window(), 2, true, 1.0, 1.0, true);
  int ran_dry = 0;
  double furthest = 0.0;
  double steepest = 0.0;  ///< the largest drop of the feed in one tick
  Setpoint s;
  for (int i = 0; i < 1000; ++i) {
    bool dry = false;
    const double starving = f.starvation_ramp(kDt, kRate, dry);
    ran_dry += dry ? 1 : 0;
    const double before = f.feed;
    s = f.advance(kDt, starving > 0.0 ? starving : kRate);
    furthest = std::max(furthest, s.pose.x());
    steepest = std::max(steepest, before - f.feed);
  }
  EXPECT_EQ(ran_dry, 1);
  EXPECT_TRUE(f.starving);
  EXPECT_FALSE(f.done()) << "held, not ended: more segments are to come";
  EXPECT_EQ(f.index, 1);
  EXPECT_EQ(f.feed, 0.0);
  EXPECT_NEAR(s.pose.x(), segments[1].end.x(), 1e-9) << "at the checked end";
  EXPECT_LE(furthest, segments[1].end.x() + 1e-12) << "never past it";
  EXPECT_TRUE(s.velocity.isZero(1e-12));
  EXPECT_LE(steepest, kRate * kDt * (1.0 + 1e-9)) << "ramped down, not cut";

  EXPECT_TRUE(f.extend(3, 1.0, false, 1.0)) << "it was starving";
  EXPECT_FALSE(f.starving);
  f.feed_target = 1.0;  // the core resumes a running program
  for (int i = 0; i < 1000 && !f.done(); ++i) f.advance(kDt, kRate);
  EXPECT_TRUE(f.done());
  EXPECT_TRUE(f.advance(kDt, kRate).pose.isApprox(segments[2].end, 1e-12));
}

TEST_F(TrajectoryFollowerTest, ABatchCheckedForALowerFeedLowersTheLimitAndTheTarget) {
  TrajectoryFollower f(window(), 2, true, 1.0, 1.0, true);
  EXPECT_DOUBLE_EQ(f.to_checked_end(), 0.2);
  EXPECT_FALSE(f.extend(3, 0.6, true, 1.0)) << "not starving";
  EXPECT_EQ(f.count, 3);
  EXPECT_DOUBLE_EQ(f.to_checked_end(), 0.3);
  EXPECT_EQ(f.feed_limit, 0.6);
  EXPECT_EQ(f.feed_target, 0.6);
  EXPECT_EQ(f.feed, 1.0) << "the feed ramps down from here";
  EXPECT_FALSE(f.extend(4, 0.8, true, 0.4));
  EXPECT_EQ(f.feed_limit, 0.6) << "never raised";
  EXPECT_EQ(f.feed_target, 0.4) << "the operator's feed, within the limit";
}

TEST_F(TrajectoryFollowerTest, ItStartsAtTheFeedItIsGiven) {
  const TrajectoryFollower f(window(), 2, true, 0.8, 0.5, true);
  EXPECT_EQ(f.feed, 0.5);
  EXPECT_EQ(f.feed_target, 0.5);
  EXPECT_EQ(f.feed_limit, 0.8);
  EXPECT_TRUE(f.program);
  EXPECT_TRUE(f.streaming);
}

TEST_F(TrajectoryFollowerTest, TheBlockIsTheRunOfSegmentsOfOneSourceLine) {
  segments[0].source_line = segments[1].source_line = 10;
  segments[2].source_line = 11;
  TrajectoryFollower f(window(), 3, true, 1.0, 1.0, false);
  EXPECT_EQ(f.block_end, 2);
  EXPECT_DOUBLE_EQ(f.to_block_end(), 0.2);
  for (int i = 0; i < 500; ++i) f.advance(kDt, kRate);  // 0.25 s: into line 11's segment
  EXPECT_EQ(f.index, 2);
  EXPECT_EQ(f.block_end, 3);
  EXPECT_NEAR(f.to_block_end(), 0.05, 1e-9);
}

TEST_F(TrajectoryFollowerTest, AMotionNotStreamedNeverStarves) {
  TrajectoryFollower f(window(), 2, true, 1.0, 1.0, false);
  for (int i = 0; i < 401; ++i) {
    bool dry = true;
    EXPECT_EQ(f.starvation_ramp(kDt, kRate, dry), 0.0);
    EXPECT_FALSE(dry);
    f.advance(kDt, kRate);
  }
  EXPECT_TRUE(f.done());
}

TEST_F(TrajectoryFollowerTest, APauseAndAStopRampToRestAResumeReleasesASingleBlockStop) {
  TrajectoryFollower f(window(), 3, true, 1.2, 1.0, false);
  f.pause();
  EXPECT_EQ(f.feed_target, 0.0);
  f.block_stop = true;  // single block: at rest at the end of the block ending at segment 2
  f.stop_at = 2;
  f.resume(0.8);
  EXPECT_EQ(f.feed_target, 0.8);
  EXPECT_FALSE(f.block_stop);
  EXPECT_EQ(f.released_block_end, 2) << "the block end it stopped at is run past";
  f.resume(0.9);
  EXPECT_EQ(f.released_block_end, 2) << "no single block stop: nothing released";
  f.block_stop = true;
  f.stop();
  EXPECT_EQ(f.feed_target, 0.0);
  EXPECT_FALSE(f.block_stop) << "a stop ramps at the full rate, not to the block's end";
}

TEST_F(TrajectoryFollowerTest, TheRestOfTheMotionIsCheckedFromWhereItIs) {
  TrajectoryFollower f(window(), 3, true, 1.2, 1.0, true);
  for (int i = 0; i < 250; ++i) f.advance(kDt, kRate);  // 0.125 s: into segment 1
  const PlanRequest r = f.rest_request(42);
  EXPECT_EQ(r.sequence, 42u);
  EXPECT_EQ(r.kind, CommandKind::select_strategy);
  EXPECT_EQ(r.segments.slots, segments.data());
  EXPECT_EQ(r.first, 1);
  EXPECT_EQ(r.count, 2) << "segments 1 and 2: the checked ones left";
  EXPECT_NEAR(r.start_time, 0.025, 1e-9);
  EXPECT_TRUE(r.open_end) << "it streams: its last segment need not end at rest";
  EXPECT_EQ(r.feed_limit, 1.2);
}

}  // namespace
}  // namespace archi
