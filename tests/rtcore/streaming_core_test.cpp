// A program longer than the core's queue, tick by tick: its first kProgramCapacity segments
// are committed with more to follow, then batches while it runs. Checked against what the
// program itself says: every segment is followed in order to the program's end, the setpoint
// never steps (its velocity changes by at most the path's own acceleration in a tick), the
// feed never drops where the queue is kept full, and where it runs dry the setpoint comes to
// rest exactly at the end of what was checked, holds without a fault, and goes on when the
// next batch is checked.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "archi/program/plan_program.hpp"
#include "archi/trajectory/sample.hpp"
#include "contour_program.hpp"
#include "core_harness.hpp"
#include "velocity_step.hpp"

namespace archi {
namespace {

using test::CoreHarness;

constexpr int kCapacity = static_cast<int>(kProgramCapacity);
constexpr int kBatch = kCapacity / 8;

/// Four turns of a circle of 0.1 mm chords at 12 m/min from the paper's start, blended within
/// 0.02 mm: about 12,600 segments, more than the core holds.
std::vector<Segment> long_contour() {
  const auto turn = test::contour(50.0, 0.1, false);
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k < 4; ++k) points.insert(points.end(), turn.begin(), turn.end() - 1);
  points.push_back(turn.back());
  const PlannedProgram planned =
      plan_program(parse_program(test::program_of(points, 12000.0, "G64 P0.02")), test::kPaperStart,
                   ProgramPlanning{});
  EXPECT_TRUE(planned.ok()) << planned.error().message;
  return planned ? planned->segments : std::vector<Segment>{};
}

StatusSnapshot status(CoreHarness& h) { return h.shared->status.load(); }

/// Sends segments [from, to) as a client does, 32 in flight (the core reads 8 a tick), and
/// commits them; the first refusal or the commit's reply.
std::optional<CommandReply> send_part(CoreHarness& h, std::span<const Segment> program, int from,
                                      int to) {
  constexpr int kInFlight = 32;
  for (int i = from; i < to; i += kInFlight) {
    std::vector<std::uint32_t> sequences;
    for (int k = i; k < std::min(i + kInFlight, to); ++k)
      sequences.push_back(
          test::push(h, Command::program_segment(program[static_cast<std::size_t>(k)])));
    if (!test::tick_until_reply(h, sequences.back())) return std::nullopt;
    for (const std::uint32_t q : sequences)
      if (auto r = test::reply_to(h, q); !r || !r->accepted) return r;
  }
  return h.send(Command::program_commit(to < static_cast<int>(program.size())));
}

/// What the run looked like, tick by tick.
struct Trace {
  double largest_velocity_step = 0.0;  ///< m/s between two ticks' setpoints
  double least_feed_after_start = 1.0;
  int ticks = 0;
};

class StreamedProgram : public ::testing::Test {
 protected:
  void SetUp() override {
    program_ = long_contour();
    ASSERT_GT(program_.size(), static_cast<std::size_t>(kCapacity + 2 * kBatch));
    ASSERT_TRUE(h_.accepted(Command::make(CommandKind::enable)));
    ASSERT_TRUE(h_.accepted(Command::make(CommandKind::program_begin)));
    const auto first = send_part(h_, program_, 0, kCapacity);
    ASSERT_TRUE(first && first->accepted) << (first ? first->message() : "no reply");
    sent_ = kCapacity;
  }

  /// One tick, keeping the velocity step and the feed.
  void tick(Trace& run) {
    const PoseRate before = from_wire(h_.core->last_sample().desired_velocity);
    h_.ticks(1);
    const TelemetrySample& s = h_.core->last_sample();
    const PoseRate after = from_wire(s.desired_velocity);
    run.largest_velocity_step =
        std::max(run.largest_velocity_step, (after - before).head<2>().norm());
    if (run.ticks++ > 400 && s.state == CoreState::moving)
      run.least_feed_after_start = std::min(run.least_feed_after_start, s.feed);
  }

  /// Ticks while the program runs (at most until `tick_limit` in all), sending the next batch
  /// whenever the core has room for it, as a client does; the batches sent. A refused batch
  /// fails the test.
  int run_topping_up(Trace& run, int tick_limit) {
    int batches = 0;
    while (h_.core->state() == CoreState::moving && run.ticks < tick_limit) {
      tick(run);
      const StatusSnapshot s = status(h_);
      const int held = s.program_segments - std::max(s.program_segment, 0);
      if (sent_ < static_cast<int>(program_.size()) && held + kBatch <= kCapacity) {
        const int to = std::min(sent_ + kBatch, static_cast<int>(program_.size()));
        const auto r = send_part(h_, program_, sent_, to);
        if (!r || !r->accepted) {
          ADD_FAILURE() << "batch refused: " << (r ? r->message() : "no reply");
          return batches;
        }
        sent_ = to;
        ++batches;
      }
    }
    return batches;
  }

  double path_velocity_step() const {
    return test::velocity_step_bound(program_, 0.0005, h_.config.control.feed_ramp_rate());
  }

  CoreHarness h_;
  std::vector<Segment> program_;
  int sent_ = 0;
};

TEST_F(StreamedProgram, TheQueueRefusesASegmentPastItsCapacityAndChangesNothing) {
  const auto r = h_.send(Command::program_segment(program_[static_cast<std::size_t>(sent_)]));
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->accepted);
  EXPECT_NE(r->message().find("queue is full"), std::string_view::npos) << r->message();
  h_.ticks(10);
  const StatusSnapshot s = status(h_);
  EXPECT_EQ(s.program, ProgramState::ready);
  EXPECT_EQ(s.program_segments, kCapacity);
  EXPECT_EQ(s.program_checked, kCapacity);
  EXPECT_TRUE(s.program_more);
  EXPECT_EQ(s.program_capacity, kCapacity);
}

TEST_F(StreamedProgram, KeptFullItRunsToItsEndAtTheFeedWithoutAStep) {
  ASSERT_TRUE(h_.accepted(Command::make(CommandKind::program_start)));
  Trace run;
  const int batches = run_topping_up(run, 40'000);
  EXPECT_EQ(sent_, static_cast<int>(program_.size()));
  EXPECT_GE(batches, 4);
  EXPECT_EQ(h_.core->state(), CoreState::enabled);
  EXPECT_EQ(h_.core->fault(), FaultCode::none);
  const StatusSnapshot s = status(h_);
  EXPECT_EQ(s.program_starved, 0u) << "the queue was kept full: the program never held";
  EXPECT_EQ(s.program, ProgramState::empty) << "a streamed program is not kept to run again";
  EXPECT_GT(run.least_feed_after_start, 0.999);
  EXPECT_LT(run.largest_velocity_step, path_velocity_step());
  const Segment& last = program_.back();
  EXPECT_LT((h_.desired() - sample(last, last.duration).pose).head<2>().norm(), 1e-9);
}

TEST_F(StreamedProgram, RunDryItHoldsAtTheEndOfWhatWasCheckedAndGoesOnWithTheNextBatch) {
  ASSERT_TRUE(h_.accepted(Command::make(CommandKind::program_start)));
  Trace run;
  // Nothing more is sent: the feed ramps down to a hold at the end of segment kCapacity.
  const Segment& checked_end = program_[static_cast<std::size_t>(kCapacity - 1)];
  const Pose hold = sample(checked_end, checked_end.duration).pose;
  int still = 0;
  while (still < 200 && run.ticks < 40'000) {
    tick(run);
    still = h_.core->last_sample().feed == 0.0 ? still + 1 : 0;
  }
  ASSERT_EQ(still, 200) << "the program did not hold";
  StatusSnapshot s = status(h_);
  EXPECT_EQ(h_.core->state(), CoreState::moving) << "holding, not ended";
  EXPECT_EQ(s.program, ProgramState::running);
  EXPECT_EQ(s.program_starved, 1u);
  EXPECT_EQ(s.fault, FaultCode::none);
  EXPECT_LT((h_.desired() - hold).head<2>().norm(), 1e-9) << "at the end of what was checked";
  EXPECT_LT(run.largest_velocity_step, path_velocity_step()) << "the hold ramps, it does not cut";

  // A batch that does not join the checked end is refused; the program still holds.
  Segment astray = program_[static_cast<std::size_t>(kCapacity)];
  astray.start.x() += 0.001;
  astray.end.x() += 0.001;
  ASSERT_TRUE(h_.accepted(Command::program_segment(astray)));
  const auto refused = h_.send(Command::program_commit(true));
  ASSERT_TRUE(refused);
  EXPECT_FALSE(refused->accepted);
  EXPECT_NE(refused->message().find("does not start where segment"), std::string_view::npos)
      << refused->message();
  h_.ticks(50);
  s = status(h_);
  EXPECT_EQ(s.program_segments, kCapacity) << "the refused batch is dropped";
  EXPECT_EQ(h_.core->last_sample().feed, 0.0);

  // The right one: the program goes on, and runs to its end once the rest follows.
  const auto r = send_part(h_, program_, kCapacity, kCapacity + kBatch);
  ASSERT_TRUE(r && r->accepted) << (r ? r->message() : "no reply");
  sent_ = kCapacity + kBatch;
  h_.ticks(400);
  EXPECT_GT(h_.core->last_sample().feed, 0.99);
  const auto rest = send_part(h_, program_, sent_, sent_ + kBatch);
  ASSERT_TRUE(rest && rest->accepted);
  sent_ += kBatch;
  run_topping_up(run, 60'000);
  EXPECT_EQ(h_.core->state(), CoreState::enabled);
  EXPECT_EQ(status(h_).program_starved, 1u) << "32 segments in flight outpace the program";
  EXPECT_LT(run.largest_velocity_step, path_velocity_step());
  const Segment& last = program_.back();
  EXPECT_LT((h_.desired() - sample(last, last.duration).pose).head<2>().norm(), 1e-9);
}

}  // namespace
}  // namespace archi
