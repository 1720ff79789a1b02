// The program queue alone: what it keeps of a program loaded, checked, run and streamed
// through its ring of kProgramCapacity slots, fed the calls Core makes for each command and
// plan verdict. A streamed run is followed tick by tick by a TrajectoryFollower on the
// queue's segments, as Core does.
#include "program_queue.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "archi/trajectory/paper_move.hpp"
#include "archi/trajectory/path.hpp"
#include "trajectory_follower.hpp"

namespace archi {
namespace {

constexpr int kCapacity = ProgramQueue::kCapacity;
constexpr double kDt = 0.0005;
constexpr double kRate = 10.0;  ///< 1/s: the feed's full ramp rate

/// Segment i of a program: 1 mm along x from the paper move's start, 10 ms long.
Segment segment(int i) {
  const Pose from = kPaperMoveStart + Pose(0.001 * i, 0.0, 0.0);
  return line_segment(from, from + Pose(0.001, 0.0, 0.0), 0.01);
}

struct ProgramQueueTest : ::testing::Test {
  /// program_begin, then segments [0, n).
  void load(int n) {
    queue->begin();
    append(0, n);
  }
  void append(int from, int to) {
    for (int i = from; i < to; ++i) queue->append(segment(i));
  }
  int free_slots(std::optional<int> followed, std::optional<int> checking_from = {}) const {
    return queue->free_slots(queue->oldest_kept(followed, checking_from));
  }

  std::unique_ptr<ProgramQueue> queue = std::make_unique<ProgramQueue>();  // 8192 segments
  MotionContext context{.holder = 7};
};

TEST_F(ProgramQueueTest, SegmentsFillTheRingUntilNoSlotIsFree) {
  load(kCapacity - 1);
  EXPECT_EQ(queue->state(), ProgramState::loading);
  EXPECT_EQ(free_slots({}), 1);
  EXPECT_NEAR(queue->motion(), 0.01 * (kCapacity - 1), 1e-9) << "the batch's durations";
  queue->append(segment(kCapacity - 1));
  EXPECT_EQ(free_slots({}), 0) << "the next segment would overwrite the program's first";
  EXPECT_EQ(queue->count(), kCapacity);
  EXPECT_EQ(queue->checked(), 0);
}

TEST_F(ProgramQueueTest, AStreamedProgramsSlotsAreFreedBehindTheRunningSegment) {
  load(kCapacity);
  queue->check_passed(1.0, true, context);
  EXPECT_EQ(free_slots(100), 0) << "not started: every segment is kept";
  queue->start();
  EXPECT_EQ(free_slots(100), 100) << "the 100 segments before the running one";
  EXPECT_EQ(free_slots(100, 60), 60) << "a pending check still reads from segment 60";
  EXPECT_EQ(free_slots({}), 0) << "a run the trajectory does not follow keeps its segments";
  // The next batch takes the freed slots: segment kCapacity sits where segment 0 was.
  append(kCapacity, kCapacity + 100);
  EXPECT_EQ(free_slots(100), 0);
  EXPECT_TRUE(queue->window()[kCapacity].start.isApprox(segment(kCapacity).start, 1e-15));
  EXPECT_TRUE(queue->window()[100].start.isApprox(segment(100).start, 1e-15))
      << "the running segment is untouched";
  EXPECT_EQ(queue->checked(), kCapacity) << "the new batch is not checked yet";
}

TEST_F(ProgramQueueTest, AProgramThatFitsStaysReadyAfterItsRun) {
  load(5);
  queue->check_passed(0.8, false, context);
  EXPECT_EQ(queue->state(), ProgramState::ready);
  queue->start();
  queue->pause();
  EXPECT_EQ(queue->state(), ProgramState::paused);
  EXPECT_FALSE(queue->run_ended()) << "nothing unloaded";
  EXPECT_EQ(queue->state(), ProgramState::ready);
  EXPECT_EQ(queue->count(), 5);
  EXPECT_EQ(queue->checked(), 5);
  EXPECT_EQ(queue->feed_limit(), 0.8);
  EXPECT_EQ(queue->context(), context);
}

TEST_F(ProgramQueueTest, AStreamedProgramIsUnloadedAtTheEndOfItsRun) {
  // Still streaming: its last segments have not come.
  load(5);
  queue->check_passed(1.0, true, context);
  queue->start();
  EXPECT_TRUE(queue->run_ended());
  EXPECT_EQ(queue->state(), ProgramState::empty);
  EXPECT_EQ(queue->count(), 0);
  EXPECT_FALSE(queue->more());
  // All of it came, but the ring no longer holds its first segments.
  load(kCapacity);
  queue->check_passed(1.0, true, context);
  queue->start();
  append(kCapacity, kCapacity + 10);
  queue->check_passed(1.0, false, context);
  EXPECT_TRUE(queue->run_ended());
  EXPECT_EQ(queue->state(), ProgramState::empty);
  EXPECT_EQ(queue->checked(), 0);
  // A batch received but not checked when the run ended: the program is not whole either.
  load(5);
  queue->check_passed(1.0, true, context);
  queue->start();
  append(5, 8);
  EXPECT_TRUE(queue->run_ended());
  EXPECT_EQ(queue->state(), ProgramState::empty);
  // Streamed, but its last batch came and the ring holds all of it: it stays.
  load(5);
  queue->check_passed(1.0, true, context);
  queue->start();
  append(5, 8);
  queue->check_passed(1.0, false, context);
  EXPECT_FALSE(queue->run_ended());
  EXPECT_EQ(queue->state(), ProgramState::ready);
  EXPECT_EQ(queue->count(), 8);
}

TEST_F(ProgramQueueTest, AProgramLoadingOrReadyIsKeptWhenNoRunEnds) {
  // A fault or a stop ends the run if one is under way: a program not started is untouched.
  load(5);
  EXPECT_FALSE(queue->run_ended());
  EXPECT_EQ(queue->state(), ProgramState::loading);
  EXPECT_EQ(queue->count(), 5);
  load(kCapacity);
  queue->check_passed(1.0, true, context);
  EXPECT_FALSE(queue->run_ended());
  EXPECT_EQ(queue->state(), ProgramState::ready) << "streamed, but not started";
  EXPECT_EQ(queue->count(), kCapacity);
}

TEST_F(ProgramQueueTest, ADroppedBatchLeavesWhatWasCheckedBeforeIt) {
  load(5);
  queue->drop_batch();
  EXPECT_EQ(queue->state(), ProgramState::empty) << "a first part dropped: no program";
  EXPECT_EQ(queue->count(), 0);
  load(5);
  queue->check_passed(1.0, true, context);
  queue->start();
  append(5, 9);
  queue->drop_batch();
  EXPECT_EQ(queue->state(), ProgramState::running) << "what was checked runs on";
  EXPECT_EQ(queue->count(), 5);
  EXPECT_EQ(queue->checked(), 5);
  EXPECT_EQ(queue->motion(), 0.0);
}

TEST_F(ProgramQueueTest, ALaterBatchCanOnlyLowerTheFeedLimitAndKeepsTheFirstPartsContext) {
  load(5);
  queue->check_passed(0.9, true, context);
  queue->start();
  append(5, 7);
  queue->check_passed(1.2, true, MotionContext{.holder = 8});
  EXPECT_EQ(queue->feed_limit(), 0.9);
  EXPECT_EQ(queue->context(), context);
  EXPECT_EQ(queue->checked(), 7);
  append(7, 9);
  queue->check_passed(0.5, false, context);
  EXPECT_EQ(queue->feed_limit(), 0.5);
  EXPECT_FALSE(queue->more());
  EXPECT_EQ(queue->state(), ProgramState::running);
}

TEST_F(ProgramQueueTest, NewWorkOffsetsUnloadAProgramNotYetStartedOnly) {
  load(5);
  EXPECT_TRUE(queue->unload_unstarted()) << "loading";
  EXPECT_EQ(queue->state(), ProgramState::empty);
  load(5);
  queue->check_passed(1.0, false, context);
  EXPECT_TRUE(queue->unload_unstarted()) << "ready";
  EXPECT_EQ(queue->count(), 0);
  load(5);
  queue->check_passed(1.0, false, context);
  queue->start();
  EXPECT_FALSE(queue->unload_unstarted()) << "running";
  EXPECT_EQ(queue->state(), ProgramState::running);
  EXPECT_EQ(queue->count(), 5);
}

// Followed tick by tick: a streamed program whose batches come late runs dry once per late
// batch, and a new run counts from none.
TEST_F(ProgramQueueTest, EachDrySpellOfARunIsCountedOnce) {
  load(4);
  queue->check_passed(1.0, true, context);
  queue->start();
  TrajectoryFollower f(queue->window(), queue->checked(), true, 1.0, 1.0, queue->more());
  const auto run_until_held = [&] {
    for (int tick = 0; tick < 400; ++tick) {
      bool dry = false;
      const double starving = f.starvation_ramp(kDt, kRate, dry);
      if (dry) queue->ran_dry();
      f.advance(kDt, starving > 0.0 ? starving : kRate);
    }
  };
  run_until_held();
  EXPECT_EQ(queue->starved(), 1u);
  EXPECT_EQ(f.feed, 0.0) << "held at the end of the checked segments";
  append(4, 8);
  queue->check_passed(1.0, true, context);
  EXPECT_TRUE(f.extend(queue->checked(), 1.0, queue->more(), 1.0));
  f.feed_target = 1.0;  // resuming, as Core does
  run_until_held();
  EXPECT_EQ(queue->starved(), 2u);
  EXPECT_TRUE(queue->run_ended());
  load(4);
  queue->check_passed(1.0, false, context);
  queue->start();
  EXPECT_EQ(queue->starved(), 0u);
}

TEST_F(ProgramQueueTest, TheStatusShowsTheProgramAsTheQueueHoldsIt) {
  load(kCapacity);
  queue->check_passed(1.0, true, context);
  queue->start();
  append(kCapacity, kCapacity + 3);
  queue->ran_dry();
  StatusSnapshot st;
  queue->fill_status(st);
  EXPECT_EQ(st.program, ProgramState::running);
  EXPECT_EQ(st.program_segments, kCapacity + 3);
  EXPECT_EQ(st.program_checked, kCapacity);
  EXPECT_TRUE(st.program_more);
  EXPECT_EQ(st.program_starved, 1u);
  EXPECT_EQ(st.program_capacity, kCapacity);
}

TEST_F(ProgramQueueTest, AFirstPartIsCheckedWholeUpToTheHighestOverride) {
  load(5);
  const PlanRequest r = queue->commit_request(9, true);
  EXPECT_EQ(r.sequence, 9u);
  EXPECT_EQ(r.kind, CommandKind::program_commit);
  EXPECT_EQ(r.first, 0);
  EXPECT_EQ(r.count, 5);
  EXPECT_EQ(r.start_time, 0.0);
  EXPECT_TRUE(r.open_end);
  EXPECT_EQ(r.feed_limit, kMaxFeedOverride);
  EXPECT_EQ(r.segments.slots, queue->window().slots);
}

TEST_F(ProgramQueueTest, ALaterBatchIsCheckedFromTheSegmentItJoinsAtTheProgramsFeed) {
  load(5);
  queue->check_passed(0.7, true, context);
  append(5, 8);
  const PlanRequest r = queue->commit_request(10, false);
  EXPECT_EQ(r.first, 4) << "the last checked segment, whose end the batch joins";
  EXPECT_EQ(r.count, 4);
  EXPECT_DOUBLE_EQ(r.start_time, 0.01) << "only that segment's end is sampled again";
  EXPECT_FALSE(r.open_end);
  EXPECT_EQ(r.feed_limit, 0.7);
}

}  // namespace
}  // namespace archi
