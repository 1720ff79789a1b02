// The core's state machine, tick by tick against the simulated plant: what it accepts, what it
// refuses, and how it stops.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "archi/model/workspace.hpp"
#include "archi/program/parse_program.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"
#include "contour_program.hpp"
#include "core_harness.hpp"

namespace archi {
namespace {

using test::CoreHarness;
using test::kPaperEnd;
using test::kPaperStart;

/// Ticks until the state is no longer `s` (at most `limit` ticks); the number of ticks.
int run_while(CoreHarness& h, CoreState s, int limit, bool beat = true) {
  int n = 0;
  while (h.core->state() == s && n < limit) {
    h.ticks(1, beat);
    ++n;
  }
  return n;
}

double nacelle_speed(const TelemetrySample& s) {
  return std::hypot(s.measured_velocity[0], s.measured_velocity[1]);
}

TEST(Core, StartsDisabledAndEnableHoldsWhereTheMachineIs) {
  CoreHarness h;
  h.ticks(10);
  EXPECT_EQ(h.core->state(), CoreState::disabled);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  EXPECT_EQ(h.core->state(), CoreState::enabled);
  h.ticks(400);
  EXPECT_LT((h.pose() - kPaperStart).head<2>().norm(), 1e-5);
  EXPECT_LT(std::abs(h.pose().z() - kPaperStart.z()), 1e-4);
}

TEST(Core, PaperMoveTracksWithinThePapersErrors) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  auto r = h.send(Command::move(kPaperEnd, 0.4, Profile::sine_ramp));
  ASSERT_TRUE(r && r->accepted) << (r ? r->message() : "no reply");
  ASSERT_EQ(h.core->state(), CoreState::moving);
  double max_xy = 0.0, max_theta = 0.0;
  int n = 0;
  while (h.core->state() == CoreState::moving && n < 2000) {
    h.ticks(1);
    ++n;
    const TelemetrySample& s = h.core->last_sample();
    max_xy = std::max({max_xy, std::abs(s.error[0]), std::abs(s.error[1])});
    max_theta = std::max(max_theta, std::abs(s.error[2]));
  }
  EXPECT_NEAR(n, 800, 3);  // 400 ms at 2 kHz
  EXPECT_EQ(h.core->state(), CoreState::enabled);
  EXPECT_LT(max_xy, 0.0025);
  EXPECT_LT(max_theta, radians(0.5));
  h.ticks(200);
  EXPECT_LT((h.pose() - kPaperEnd).head<2>().norm(), 1e-4);
  EXPECT_LT(std::abs(h.pose().z() - kPaperEnd.z()), radians(0.01));
}

struct Refusal {
  const char* what;
  Command command;
  RejectReason reason;
};

Command with_kind(std::uint16_t kind) {
  Command c;
  c.kind = static_cast<CommandKind>(kind);
  return c;
}

TEST(Core, RefusesBadCommandsAndNothingMoves) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  h.ticks(100);
  const Pose hold = h.desired();  // where enabling found the machine (encoder counts)
  const double nan = std::nan("");
  const double inf = INFINITY;
  Command bad_profile = Command::move(kPaperEnd, 0.4, Profile::sine_ramp);
  bad_profile.profile = static_cast<Profile>(7);
  Command bad_strategy = Command::select_strategy(Strategy::two_arm, 0.0);
  bad_strategy.strategy = static_cast<Strategy>(9);
  Command bad_segment_kind;
  bad_segment_kind.kind = CommandKind::program_segment;
  bad_segment_kind.segment.kind = static_cast<SegmentKind>(5);
  bad_segment_kind.segment.duration = 1.0;
  const Refusal refusals[] = {
      {"NaN target", Command::move(Pose(nan, -0.6, 0.0), 0.4, Profile::sine_ramp),
       RejectReason::not_finite},
      {"infinite duration", Command::move(kPaperEnd, inf, Profile::sine_ramp),
       RejectReason::not_finite},
      {"NaN jog", Command::jog(PoseRate(nan, 0, 0), 0.1), RejectReason::not_finite},
      {"infinite jog", Command::jog(PoseRate(0, inf, 0), 0.1), RejectReason::not_finite},
      {"target beyond the strokes", Command::move(Pose(3.0, -0.5, 0.0), 1.0, Profile::sine_ramp),
       RejectReason::workspace},
      {"target with flat arms", Command::move(Pose(1.15, -0.05, 0.0), 1.0, Profile::sine_ramp),
       RejectReason::workspace},
      {"paper move too fast for the drives", Command::move(kPaperEnd, 0.38, Profile::sine_ramp),
       RejectReason::drive_speed},
      {"absurd duration", Command::move(kPaperEnd, 1e6, Profile::sine_ramp),
       RejectReason::out_of_range},
      {"zero duration", Command::move(kPaperEnd, 0.0, Profile::sine_ramp),
       RejectReason::out_of_range},
      {"jog over its speed limit", Command::jog(PoseRate(3.0, 0, 0), 0.1),
       RejectReason::out_of_range},
      {"jog lease too long", Command::jog(PoseRate(0.1, 0, 0), 5.0), RejectReason::out_of_range},
      {"unknown command", with_kind(99), RejectReason::unknown_command},
      {"unknown profile", bad_profile, RejectReason::unknown_value},
      {"unknown strategy", bad_strategy, RejectReason::unknown_value},
      {"unknown segment kind", bad_segment_kind, RejectReason::unknown_value},
      {"negative gain", Command::set_gains({-1.0, 1.0, 1.0}, {1.0, 1.0, 1.0}),
       RejectReason::out_of_range},
      {"NaN gain", Command::set_gains({1.0, 1.0, 1.0}, {nan, 1.0, 1.0}), RejectReason::not_finite},
      {"feed override above 150 %", Command::feed_override(1.51), RejectReason::out_of_range},
      {"preload beyond half the force limit", Command::select_strategy(Strategy::two_arm, 500.0),
       RejectReason::out_of_range},
  };
  for (const Refusal& f : refusals) {
    const auto r = h.send(f.command);
    ASSERT_TRUE(r) << f.what << ": no reply";
    EXPECT_FALSE(r->accepted) << f.what;
    EXPECT_EQ(r->reason, f.reason) << f.what << ": " << r->message();
    EXPECT_FALSE(r->message().empty()) << f.what;
    h.ticks(40);
    EXPECT_EQ(h.core->state(), CoreState::enabled) << f.what;
    EXPECT_LT((h.pose() - kPaperStart).head<2>().norm(), 1e-5) << f.what;
    EXPECT_EQ(h.desired(), hold) << f.what;
  }
  // A record damaged after its checksum was computed.
  Command c = Command::move(kPaperEnd, 0.4, Profile::sine_ramp);
  c.sequence = 1000;
  c.checksum = command_checksum(c);
  c.pose[0] += 0.01;
  ASSERT_TRUE(h.shared->commands.push(c));
  h.ticks(2);
  const auto r = h.shared->replies.pop();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->sequence, 1000u);
  EXPECT_EQ(r->reason, RejectReason::corrupt_record);
  h.ticks(40);
  EXPECT_EQ(h.core->state(), CoreState::enabled);
  EXPECT_EQ(h.desired(), hold);
}

TEST(Core, RefusesMotionInTheWrongState) {
  CoreHarness h;
  auto r = h.send(Command::move(kPaperEnd, 0.4, Profile::sine_ramp));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, RejectReason::wrong_state) << r->message();
  r = h.send(Command::jog(PoseRate(0.1, 0, 0), 0.1));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, RejectReason::wrong_state);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, 0.4, Profile::sine_ramp)));
  r = h.send(Command::make(CommandKind::disable));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, RejectReason::not_at_rest);
  r = h.send(Command::set_gains({1e5, 1e5, 1e3}, {1e3, 1e3, 5}));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, RejectReason::wrong_state);
}

TEST(Core, JogStopsAtTheWorkspaceBoundaryWithoutAFault) {
  CoreHarness h(kPaperEnd);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  // +x at full jog speed until the strokes stop it, renewing the lease every 50 ms.
  bool boundary = false;
  for (int i = 0; i < 200 && !boundary; ++i) {
    ASSERT_TRUE(h.accepted(Command::jog(PoseRate(0.25, 0, 0), 0.15)));
    h.ticks(100);
    boundary = (h.core->last_sample().flags & kJogAtBoundary) != 0;
  }
  ASSERT_TRUE(boundary);
  h.ticks(600);
  EXPECT_EQ(h.core->state(), CoreState::enabled);
  EXPECT_EQ(h.core->fault(), FaultCode::none);
  EXPECT_TRUE(check_workspace(h.config.machine, h.desired()).ok());
  EXPECT_GT(h.desired().x(), kPaperEnd.x() + 0.05);
  // At the boundary: within the jog's stopping distance (15.6 mm at 0.25 m/s, 2 m/s²) of it.
  EXPECT_FALSE(check_workspace(h.config.machine, h.desired() + Pose(0.02, 0.0, 0.0)).ok());
  // It still jogs away from the boundary.
  ASSERT_TRUE(h.accepted(Command::jog(PoseRate(-0.1, 0, 0), 0.15)));
  const double before = h.desired().x();
  h.ticks(100);
  EXPECT_LT(h.desired().x(), before);
}

TEST(Core, JogEndsWhenItsLeaseRunsOut) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::jog(PoseRate(0.1, 0, 0), 0.15)));
  const int n = run_while(h, CoreState::jogging, 4000);
  // 0.15 s lease, then 0.1 m/s decelerates at 2 m/s² in 0.05 s.
  EXPECT_NEAR(n * 0.0005, 0.2, 0.01);
  EXPECT_EQ(h.core->state(), CoreState::enabled);
  const double travelled = h.desired().x() - kPaperStart.x();
  EXPECT_GT(travelled, 0.01);
  EXPECT_LT(travelled, 0.1 * 0.2);
}

TEST(Core, LosingTheConsoleMidMoveStopsAlongThePathAndLatches) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, 3.0, Profile::sine_ramp)));
  h.ticks(2000);  // 1 s in, cruising
  ASSERT_EQ(h.core->state(), CoreState::moving);
  ASSERT_GT(nacelle_speed(h.core->last_sample()), 0.05);
  // The console stops beating.
  int ticks_to_stop = 0, ticks_to_rest = -1;
  const Eigen::Vector2d a = kPaperStart.head<2>(), b = kPaperEnd.head<2>();
  double off_path = 0.0;
  for (int i = 0; i < 4000 && h.core->state() != CoreState::fault; ++i) {
    h.ticks(1, false);
    const TelemetrySample& s = h.core->last_sample();
    if (h.core->state() == CoreState::moving) ++ticks_to_stop;
    const Eigen::Vector2d p(s.desired[0], s.desired[1]);
    const Eigen::Vector2d d = (b - a).normalized();
    off_path = std::max(off_path, std::abs(d.x() * (p - a).y() - d.y() * (p - a).x()));
    if (ticks_to_rest < 0 && nacelle_speed(s) < 0.005 && h.core->state() != CoreState::moving)
      ticks_to_rest = i;
  }
  EXPECT_EQ(h.core->state(), CoreState::fault);
  EXPECT_EQ(h.core->fault(), FaultCode::console_lost);
  EXPECT_NEAR(ticks_to_stop * 0.0005, 0.2, 0.002);  // the console timeout
  ASSERT_GE(ticks_to_rest, 0);
  EXPECT_LT(ticks_to_rest * 0.0005, 0.2 + 0.1 + 0.05);  // timeout, feed ramp, settling
  EXPECT_LT(off_path, 1e-6);  // decelerated along the line (from the held, encoder-read start)
  // A new client: reset at rest, then enable again.
  h.attach();
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::reset)));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
}

TEST(Core, EstopDuringAMoveIsAControlledStopThenDrivesOff) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, 2.0, Profile::sine_ramp)));
  h.ticks(1000);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::estop)));
  EXPECT_EQ(h.core->state(), CoreState::stopping);
  auto r = h.send(Command::make(CommandKind::reset));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, RejectReason::not_at_rest);
  double peak_force = 0.0;
  while (h.core->state() == CoreState::stopping) {
    h.ticks(1);
    for (double f : h.core->last_sample().drive_force)
      peak_force = std::max(peak_force, std::abs(f));
  }
  EXPECT_EQ(h.core->state(), CoreState::fault);
  EXPECT_EQ(h.core->fault(), FaultCode::estop);
  EXPECT_LE(peak_force, h.config.machine.limits.drive_force);
  EXPECT_EQ(h.core->last_sample().flags & kDrivesEnabled, 0u);
  r = h.send(Command::move(kPaperEnd, 1.0, Profile::sine_ramp));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, RejectReason::fault_latched);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::reset)));
  EXPECT_EQ(h.core->state(), CoreState::disabled);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
}

TEST(Core, EstopRequestWorksWithoutTheCommandChannel) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  h.shared->client.estop_requests.fetch_add(1);
  h.ticks(100);
  EXPECT_EQ(h.core->fault(), FaultCode::estop);
  EXPECT_EQ(h.core->state(), CoreState::fault);
}

TEST(Core, FollowingErrorLatchesAndCutsTheDrives) {
  MachineConfig weak;
  weak.control.feedforward = false;  // with the model's feed-forward even weak gains track
  CoreHarness h(kPaperStart, weak);
  ASSERT_TRUE(h.accepted(Command::set_gains({100.0, 100.0, 1.0}, {0.0, 0.0, 0.0})));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, 0.5, Profile::sine_ramp)));
  run_while(h, CoreState::moving, 4000);
  EXPECT_EQ(h.core->state(), CoreState::fault);
  EXPECT_EQ(h.core->fault(), FaultCode::following_error);
  EXPECT_EQ(h.core->last_sample().flags & kDrivesEnabled, 0u);
}

TEST(Core, ProgramRunsItsSegmentsInOrder) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  const Pose mid(1.15, -0.55, radians(45.0));
  Segment a = line_segment(kPaperStart, mid, 0.5);
  a.source_line = 10;
  Segment b = line_segment(mid, kPaperEnd, 0.5, Profile::quintic);
  b.source_line = 20;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_begin)));
  ASSERT_TRUE(h.accepted(Command::program_segment(a)));
  ASSERT_TRUE(h.accepted(Command::program_segment(b)));
  auto r = h.send(Command::make(CommandKind::program_commit));
  ASSERT_TRUE(r && r->accepted) << (r ? r->message() : "no reply");
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_start)));
  bool saw10 = false, saw20 = false;
  while (h.core->state() == CoreState::moving) {
    h.ticks(1);
    const int line = h.core->last_sample().program_line;
    if (line == 10) {
      EXPECT_FALSE(saw20);
      saw10 = true;
    }
    if (line == 20) saw20 = true;
  }
  EXPECT_TRUE(saw10 && saw20);
  EXPECT_EQ(h.core->state(), CoreState::enabled);
  h.ticks(200);
  EXPECT_LT((h.pose() - kPaperEnd).head<2>().norm(), 1e-4);
  // It starts where the machine holds only.
  r = h.send(Command::make(CommandKind::program_start));
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->accepted);
}

TEST(Core, PauseAndResumeAProgram) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  Segment a = line_segment(kPaperStart, kPaperEnd, 2.0);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_begin)));
  ASSERT_TRUE(h.accepted(Command::program_segment(a)));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_commit)));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_start)));
  h.ticks(1000);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_pause)));
  h.ticks(600);
  const Pose paused = h.desired();
  h.ticks(400);
  EXPECT_EQ(h.desired(), paused);
  EXPECT_EQ(h.core->state(), CoreState::moving);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_resume)));
  run_while(h, CoreState::moving, 10000);
  EXPECT_EQ(h.core->state(), CoreState::enabled);
  EXPECT_EQ(h.desired(), kPaperEnd);
}

/// Runs the move to `to` in `duration` s at a feed override of 150 %: the ticks it took, the
/// feed limit the core published while it ran, and its largest drive speed and force.
struct FastMove {
  int ticks = 0;
  double feed_limit = 0.0;
  double peak_speed = 0.0;  ///< m/s, from the drive positions tick to tick
  double peak_force = 0.0;  ///< N, written
  double peak_feed = 0.0;
};
FastMove move_at_150_percent(CoreHarness& h, const Pose& to, double duration) {
  FastMove m;
  EXPECT_TRUE(h.accepted(Command::feed_override(1.5)));
  const auto r = h.send(Command::move(to, duration, Profile::sine_ramp));
  EXPECT_TRUE(r && r->accepted) << (r ? r->message() : "no reply");
  Vec4 q = h.core->last_sample().drive_position;
  while (h.core->state() == CoreState::moving && m.ticks < 20000) {
    h.ticks(1);
    ++m.ticks;
    const TelemetrySample& s = h.core->last_sample();
    for (int i = 0; i < 4; ++i) {
      m.peak_speed = std::max(m.peak_speed, std::abs(s.drive_position[i] - q[i]) / 0.0005);
      m.peak_force = std::max(m.peak_force, std::abs(s.drive_force[i]));
    }
    q = s.drive_position;
    m.peak_feed = std::max(m.peak_feed, s.feed);
    if (m.ticks == 100) m.feed_limit = h.shared->status.load().feed_limit;
  }
  return m;
}

TEST(Core, FeedOverrideAbove100IsGrantedOnlyAsFarAsThePlanCheckCovered) {
  CoreHarness h;
  const Limits& limits = h.config.machine.limits;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  // The paper's move in 0.4 s is near the drive speed limit (0.38 s is refused): 150 % would
  // pass it, so the core runs it at what its check covered.
  const FastMove near = move_at_150_percent(h, kPaperEnd, 0.4);
  EXPECT_LT(near.feed_limit, 1.5);
  EXPECT_GE(near.feed_limit, 1.0);
  EXPECT_NEAR(near.peak_feed, near.feed_limit, 1e-12);
  EXPECT_NEAR(near.ticks, 800 / near.feed_limit, 20);
  EXPECT_LE(near.peak_speed, limits.drive_speed * 1.02);
  EXPECT_LE(near.peak_force, limits.drive_force);
  h.ticks(200);
  // Back in 1.2 s: far from every limit, 150 % is granted and it takes 0.8 s.
  const FastMove slow = move_at_150_percent(h, kPaperStart, 1.2);
  EXPECT_DOUBLE_EQ(slow.feed_limit, 1.5);
  EXPECT_NEAR(slow.peak_feed, 1.5, 1e-12);
  EXPECT_NEAR(slow.ticks, 1600, 20);
  EXPECT_LE(slow.peak_force, limits.drive_force);
  EXPECT_EQ(h.core->state(), CoreState::enabled);
  std::cout << "[measured] 150 % asked: the 0.4 s paper move granted " << 100 * near.feed_limit
            << " % (" << near.ticks << " ticks, peak drive speed " << near.peak_speed << " m/s of "
            << limits.drive_speed << "); the 1.2 s one 150 % (" << slow.ticks << " ticks)\n";
}

TEST(Core, SingleBlockPausesAtRestWhereEachBlockOfABlendedProgramEnds) {
  // Three blended lines (G64): the path runs through their joins at speed.
  const ParsedProgram parsed =
      parse_program("G90 G21 G64 P0.05 F3000\nG1 X1000\nG1 X1000 Y-530\nG1 X1040 Y-530\nM2\n");
  ASSERT_TRUE(parsed.ok());
  const PlannedProgram planned = plan_program(parsed, kPaperStart, ProgramPlanning{});
  ASSERT_TRUE(planned.ok()) << planned.error().message;
  auto block_end = [&](int line) {  // where the segments of `line` end
    Pose end = Pose::Zero();
    for (const Segment& seg : planned->segments)
      if (seg.source_line == line) end = seg.end;
    return end;
  };
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::single_block(true)));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_begin)));
  for (const Segment& seg : planned->segments)
    ASSERT_TRUE(h.accepted(Command::program_segment(seg)));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_commit)));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_start)));
  const double rate = h.config.control.feed_ramp_rate();
  double feed = 1.0, steepest = 0.0;
  int pauses = 0;
  for (const int line : {2, 3}) {
    // Runs at full feed to near the block's end, then ramps down to rest there.
    int n = 0;
    while (!(h.core->last_sample().feed == 0.0 && h.core->state() == CoreState::moving) &&
           n < 20000) {
      h.ticks(1);
      ++n;
      const double f = h.core->last_sample().feed;
      steepest = std::max(steepest, (feed - f) / 0.0005);
      feed = f;
    }
    ASSERT_EQ(h.core->last_sample().feed, 0.0) << "line " << line;
    ++pauses;
    EXPECT_EQ(h.shared->status.load().program, ProgramState::paused);
    EXPECT_LT((h.desired() - block_end(line)).head<2>().norm(), 2e-6) << "line " << line;
    h.ticks(200);  // it stays there
    EXPECT_LT((h.desired() - block_end(line)).head<2>().norm(), 2e-6) << "line " << line;
    EXPECT_EQ(h.core->state(), CoreState::moving);
    ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_resume)));
    feed = 1.0;
    h.ticks(400);  // back at speed, into the next block
  }
  // The last block ends at rest: the program ends, no pause.
  run_while(h, CoreState::moving, 20000);
  EXPECT_EQ(h.core->state(), CoreState::enabled);
  EXPECT_EQ(pauses, 2);
  EXPECT_LT((h.desired() - block_end(4)).head<2>().norm(), 1e-9);
  // Never steeper than the feed change the plan check covered.
  EXPECT_LE(steepest, rate * (1.0 + 1e-9));
  EXPECT_GT(steepest, 0.5 * rate);
}

// The feed override changed while the setpoint is inside a corner's blend (to 50 %, 150 %,
// 25 %): the setpoint stays within P of the programmed lines, the feed changes no faster than
// the ramp the plan check covered, and the setpoint's acceleration stays within what the
// path's own derivatives allow at those feeds: |ẍ| ≤ f² max|x_ττ| + ḟ max|x_τ|, with x(τ)
// the planned segments sampled at the programmed feed (ẋ = f x_τ, ẍ = f² x_ττ + ḟ x_τ).
TEST(Core, FeedOverrideChangedInsideABlendStaysOnThePathAndSmooth) {
  const std::vector<Eigen::Vector2d> corners = {
      {0.95, -0.50}, {1.00, -0.50}, {1.00, -0.53}, {1.04, -0.53}, {1.04, -0.50}};
  const double tolerance = 0.05e-3;
  const ParsedProgram parsed =
      parse_program("G90 G21 G64 P0.05 F3000\nG1 X1000\nG1 Y-530\nG1 X1040\nG1 Y-500\nM2\n");
  ASSERT_TRUE(parsed.ok());
  const PlannedProgram planned = plan_program(parsed, kPaperStart, ProgramPlanning{});
  ASSERT_TRUE(planned.ok()) << planned.error().message;
  // Each corner's blend: the arc around it, reached within `reach` of the corner.
  struct Blend {
    Eigen::Vector2d corner;
    double reach = 0.0;
  };
  std::vector<Blend> blends;
  double max_first = 0.0, max_second = 0.0;  // |x_τ|, |x_ττ| in XY at the programmed feed
  for (const Segment& seg : planned->segments) {
    for (double t = 0.0; t <= seg.duration; t += 1e-4) {
      const Setpoint p = sample(seg, t);
      max_first = std::max(max_first, p.velocity.head<2>().norm());
      max_second = std::max(max_second, p.acceleration.head<2>().norm());
    }
    if (seg.kind != SegmentKind::arc) continue;
    for (std::size_t k = 1; k + 1 < corners.size(); ++k)
      if ((seg.center.head<2>() - corners[k]).norm() < 1e-3)
        blends.push_back({corners[k], (seg.start.head<2>() - corners[k]).norm()});
  }
  ASSERT_EQ(blends.size(), 3u) << "one blend at each of the three corners";

  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_begin)));
  for (const Segment& seg : planned->segments)
    ASSERT_TRUE(h.accepted(Command::program_segment(seg)));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_commit)));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_start)));

  const double dt = 0.0005, rate = h.config.control.feed_ramp_rate();
  const double overrides[] = {0.5, 1.5, 0.25};
  std::size_t changed = 0;
  std::vector<std::uint64_t> posted;  // the override commands, sent without pausing the ticks
  std::vector<CommandReply> replies;
  std::vector<Eigen::Vector2d> x;
  std::vector<double> feeds;
  double deviation = 0.0, peak_force = 0.0, top_feed = 0.0;
  int saturated = 0;
  while (h.core->state() == CoreState::moving && x.size() < 40000) {
    const TelemetrySample& s = h.core->last_sample();
    const Eigen::Vector2d at(s.desired[0], s.desired[1]);
    if (changed < blends.size() && (at - blends[changed].corner).norm() < blends[changed].reach)
      posted.push_back(h.post(Command::feed_override(overrides[changed++])));
    h.ticks(1);
    while (auto r = h.shared->replies.pop()) replies.push_back(*r);
    const TelemetrySample& n = h.core->last_sample();
    if (n.state != CoreState::moving) break;  // the program's end: holding
    x.emplace_back(n.desired[0], n.desired[1]);
    feeds.push_back(n.feed);
    top_feed = std::max(top_feed, n.feed);
    deviation = std::max(deviation, test::distance_to_polyline(x.back(), corners));
    for (double f : n.drive_force) peak_force = std::max(peak_force, std::abs(f));
    if ((n.flags & kSaturated) != 0) ++saturated;
  }
  EXPECT_EQ(changed, 3u) << "every change came inside its blend";
  for (const std::uint64_t p : posted) {
    const auto r = std::find_if(replies.begin(), replies.end(),
                                [&](const CommandReply& c) { return c.sequence == p; });
    ASSERT_NE(r, replies.end()) << "no reply to override " << p;
    EXPECT_TRUE(r->accepted) << r->message();
  }
  EXPECT_EQ(h.core->state(), CoreState::enabled) << h.shared->status.load().fault_message();
  EXPECT_LT((h.desired().head<2>() - corners.back()).norm(), 1e-9) << "the program's end";
  EXPECT_NEAR(feeds.back(), 0.25, 1e-12) << "the last override reached, until the end";
  EXPECT_LE(deviation, tolerance + 1e-9);
  EXPECT_EQ(saturated, 0);
  EXPECT_LE(peak_force, h.config.machine.limits.drive_force);
  double steepest_feed = 0.0, largest_acceleration = 0.0;
  for (std::size_t k = 1; k < feeds.size(); ++k)
    steepest_feed = std::max(steepest_feed, std::abs(feeds[k] - feeds[k - 1]) / dt);
  for (std::size_t k = 1; k + 1 < x.size(); ++k)
    largest_acceleration =
        std::max(largest_acceleration, (x[k + 1] - 2.0 * x[k] + x[k - 1]).norm() / (dt * dt));
  const double bound = top_feed * top_feed * max_second + rate * max_first;
  EXPECT_LE(steepest_feed, rate * (1.0 + 1e-9));
  EXPECT_GT(top_feed, 1.0) << "150 % was granted, at least in part";
  EXPECT_LE(largest_acceleration, bound * 1.01);
  std::cout << "[measured] override changed in three blends (50, 150, 25 %): deviation "
            << deviation * 1e3 << " mm (P " << tolerance * 1e3 << "), top feed " << 100 * top_feed
            << " %, steepest feed change " << steepest_feed << "/s (ramp " << rate
            << "/s), largest acceleration " << largest_acceleration << " m/s² (bound " << bound
            << "), peak force " << peak_force << " N\n";
}

TEST(Core, ClientOfAnotherProtocolVersionIsRefusedAndRecorded) {
  CoreHarness h;
  h.attach(kProtocolVersion + 6);
  auto r = h.send(Command::make(CommandKind::enable));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, RejectReason::version_mismatch);
  EXPECT_NE(r->message().find(std::to_string(kProtocolVersion + 6)), std::string_view::npos);
  h.ticks(40);
  EXPECT_EQ(h.core->state(), CoreState::disabled);
  StatusSnapshot s;
  ASSERT_TRUE(h.shared->status.try_load(s));
  EXPECT_EQ(s.rejected_client_version, kProtocolVersion + 6);
}

}  // namespace
}  // namespace archi
