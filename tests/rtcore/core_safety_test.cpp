// The core's safety rules, tick by tick against the simulated plant: plans start only in the
// context they were checked in, stops cancel pending checks, a stalled loop and a shutdown
// are controlled stops, velocity estimates use the true period, the final guard on the drive
// command, and enable refused while the drives report a fault.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <vector>

#include "archi/motion/plan_check.hpp"
#include "archi/trajectory/path.hpp"
#include "core_harness.hpp"
#include "drive_guard.hpp"

namespace archi {
namespace {

using test::CoreHarness;
using test::kPaperEnd;
using test::kPaperStart;

using test::kHolder;
using test::kOtherHolder;
using test::push;
using test::replies_for;
using test::reply_to;
using test::tick_until_reply;

double nacelle_speed(const TelemetrySample& s) {
  return std::hypot(s.measured_velocity[0], s.measured_velocity[1]);
}

CoreSettings measured_period_settings() {
  CoreSettings s = CoreHarness::make_settings();
  s.measured_period = true;  // as on hardware: the controller uses each tick's period
  return s;
}

/// `ticks` ticks during which the loop is away: the amplifiers hold the last force and the
/// plant moves on in real time; then one tick whose period covers the whole gap.
void stall(CoreHarness& h, int ticks) {
  const DriveForces held = from_wire(h.core->last_sample().drive_force);
  for (int i = 0; i < ticks - 1; ++i) h.drives.write(held);
  TickTiming t;
  h.now_ns += ticks * h.period_ns;
  t.wake_ns = h.now_ns;
  t.period_ns = ticks * h.period_ns;
  t.wake_latency_ns = (ticks - 1) * h.period_ns;
  t.overrun = true;
  h.heartbeat();
  h.core->tick(t);
}

// ------------------------------------------------------------------ context ---

TEST(CoreSafety, AStrategyChangeWhileACheckIsPendingIsRefused) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  const std::uint32_t move = push(h, Command::move(kPaperEnd, 0.6, Profile::sine_ramp));
  h.tick(false);  // the check is queued, not served
  const std::uint32_t change = push(h, Command::select_strategy(Strategy::two_arm, 375.0));
  const std::optional<CommandReply> refused = tick_until_reply(h, change);
  ASSERT_TRUE(refused);
  EXPECT_FALSE(refused->accepted);
  EXPECT_NE(refused->message().find("plan check"), std::string_view::npos) << refused->message();
  EXPECT_EQ(h.core->last_sample().strategy, Strategy::min_infinity);
  h.planner.serve_once();
  const std::optional<CommandReply> started = tick_until_reply(h, move);
  ASSERT_TRUE(started);
  EXPECT_TRUE(started->accepted) << started->message();
  EXPECT_EQ(h.core->state(), CoreState::moving);
  EXPECT_EQ(h.core->last_sample().strategy, Strategy::min_infinity);
}

TEST(CoreSafety, ACheckedMoveDoesNotStartForANewHolderOfTheChannel) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  const std::uint32_t move = push(h, Command::move(kPaperEnd, 0.6, Profile::sine_ramp));
  h.tick(false);
  // The client that asked dies; another takes the channel before the check is done.
  h.shared->client.token.store(kOtherHolder);
  h.tick(false);
  h.planner.serve_once();
  const std::optional<CommandReply> r = tick_until_reply(h, move);
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->accepted);
  EXPECT_NE(r->message().find("another client took the command channel"), std::string_view::npos)
      << r->message();
  EXPECT_EQ(h.core->state(), CoreState::enabled);
}

TEST(CoreSafety, AProgramCheckedByAnotherHolderDoesNotStart) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  const Pose mid(1.15, -0.55, radians(45.0));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_begin)));
  ASSERT_TRUE(h.accepted(Command::program_segment(line_segment(kPaperStart, mid, 1.0))));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_commit)));
  h.shared->client.token.store(kOtherHolder);
  h.tick();
  const std::uint32_t start = push(h, Command::make(CommandKind::program_start));
  const std::optional<CommandReply> r = tick_until_reply(h, start, kOtherHolder);
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->accepted);
  EXPECT_NE(r->message().find("another client"), std::string_view::npos) << r->message();
  EXPECT_EQ(h.core->state(), CoreState::enabled);
}

// ------------------------------------------------------- feed change check ---

TEST(CoreSafety, EveryStopAlongAMoveTheCheckAcceptedStaysWithinTheForceLimit) {
  // Drives just strong enough for the paper's move as the plan check sees it; then an e-stop
  // at 40 instants along the move, each in a fresh core: the stop ramp never needs more than
  // the drives have (no tick saturated, no force beyond the limit).
  MachineConfig config;
  const PlanVerdict need =
      check_plan(config.machine, config.control, line_segment(kPaperStart, kPaperEnd, 0.4));
  ASSERT_TRUE(need.ok);
  config.machine.limits.drive_force = 1.03 * std::max(need.peak_drive_force, need.peak_ramp_force);
  double peak = 0.0;
  int saturated = 0;
  for (int k = 0; k < 40; ++k) {
    CoreHarness h(kPaperStart, config);
    ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
    const std::optional<CommandReply> r = h.send(Command::move(kPaperEnd, 0.4, Profile::sine_ramp));
    ASSERT_TRUE(r && r->accepted) << (r ? r->message() : "no reply");
    h.ticks(20 * k);  // the stop at 10 ms × k into the move
    h.shared->client.estop_requests.fetch_add(1);
    for (int i = 0; i < 1000 && h.core->state() != CoreState::fault; ++i) {
      h.ticks(1);
      const TelemetrySample& s = h.core->last_sample();
      if (s.flags & kSaturated) ++saturated;
      for (double f : s.drive_force) peak = std::max(peak, std::abs(f));
    }
    EXPECT_EQ(h.core->state(), CoreState::fault);
  }
  std::printf(
      "[measured] e-stops along the paper's move with %.1f N drives: peak %.1f N, %d saturated "
      "ticks\n",
      config.machine.limits.drive_force, peak, saturated);
  EXPECT_EQ(saturated, 0);
  EXPECT_LE(peak, config.machine.limits.drive_force);
}

// ------------------------------------------------------------ cancellation ---

TEST(CoreSafety, AnEstopCancelsAPendingCheckAndAnswersItAtOnce) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  const std::uint32_t move = push(h, Command::move(kPaperEnd, 600.0, Profile::sine_ramp));
  h.tick(false);
  h.shared->client.estop_requests.fetch_add(1);
  h.tick(false);
  const std::optional<CommandReply> r = reply_to(h, move);
  ASSERT_TRUE(r) << "the pending move was not answered in the tick of the e-stop";
  EXPECT_FALSE(r->accepted);
  EXPECT_EQ(r->reason, RejectReason::plan_cancelled) << r->message();
  // The planner, told to stop, finishes at once; its late result starts nothing and is not
  // answered twice.
  h.planner.serve_once();
  for (int i = 0; i < 20; ++i) h.tick(false);
  EXPECT_EQ(replies_for(h, move).size(), 1u);
  EXPECT_EQ(h.core->fault(), FaultCode::estop);
  EXPECT_NE(h.core->state(), CoreState::moving);
}

/// The paper's path as a move of `duration` s, for the planner alone.
PlanRequest paper_path_request(const MachineConfig& config, double duration) {
  PlanRequest r;
  r.kind = CommandKind::move;
  r.from = to_wire(kPaperStart);
  r.to = to_wire(kPaperEnd);
  r.duration = duration;
  r.control = config.control;
  return r;
}

TEST(CoreSafety, ACancelledCheckEndsEarly) {
  MachineConfig config;
  Planner planner(config.machine);
  const std::uint64_t ticket = planner.request(paper_path_request(config, 600.0));
  ASSERT_NE(ticket, 0u);
  planner.cancel(ticket);
  ASSERT_TRUE(planner.serve_once());
  const std::optional<PlanResult> result = planner.result();
  ASSERT_TRUE(result);
  EXPECT_FALSE(result->ok);
  EXPECT_EQ(result->reason, RejectReason::plan_cancelled) << text_of(result->text);
  EXPECT_EQ(result->ticket, ticket);
}

TEST(CoreSafety, APlanCheckPastItsTimeLimitIsRefusedWithThatReason) {
  MachineConfig config;
  Planner planner(config.machine, 0.0);  // any check runs past a zero limit
  ASSERT_NE(planner.request(paper_path_request(config, 10.0)), 0u);
  ASSERT_TRUE(planner.serve_once());
  const std::optional<PlanResult> result = planner.result();
  ASSERT_TRUE(result);
  EXPECT_EQ(result->reason, RejectReason::plan_cancelled);
  EXPECT_NE(std::string_view(result->text).find("limit"), std::string_view::npos)
      << text_of(result->text);
}

// ----------------------------------------------------------------- stalls ---

TEST(CoreSafety, ALoopStallWithTheDrivesOnLatchesAndStopsAlongThePath) {
  CoreHarness h(kPaperStart, MachineConfig{}, measured_period_settings());
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, 3.0, Profile::sine_ramp)));
  h.ticks(2000);  // cruising
  ASSERT_EQ(h.core->state(), CoreState::moving);
  stall(h, 25);  // 12.5 ms away
  EXPECT_EQ(h.core->fault(), FaultCode::loop_stalled);
  EXPECT_EQ(h.core->state(), CoreState::stopping) << "a controlled stop, not drives cut at speed";
  const std::string text(h.shared->status.load().fault_message());
  EXPECT_NE(text.find("12.5 ms between two ticks"), std::string::npos) << text;
  int ticks = 0;
  double last_speed = 0.0;
  while (h.core->state() == CoreState::stopping && ticks < 4000) {
    last_speed = nacelle_speed(h.core->last_sample());
    h.ticks(1);
    ++ticks;
  }
  EXPECT_EQ(h.core->state(), CoreState::fault);
  EXPECT_EQ(h.core->fault(), FaultCode::loop_stalled);
  EXPECT_LT(last_speed, 0.01) << "drives went off at speed";
  EXPECT_LT(ticks * 0.0005, 0.3);
}

TEST(CoreSafety, AStallWithTheDrivesOffIsNoFault) {
  CoreHarness h(kPaperStart, MachineConfig{}, measured_period_settings());
  h.ticks(10);
  stall(h, 40);
  h.ticks(10);
  EXPECT_EQ(h.core->fault(), FaultCode::none);
  EXPECT_EQ(h.core->state(), CoreState::disabled);
}

TEST(CoreSafety, ALateTickBelowTheStallLimitMeasuresTheTrueDriveSpeed) {
  // A 3.5 ms gap near the move's peak drive speed (2.4 m/s), below a 4 ms stall limit:
  // measured over the nominal period (or a clamped one) the drives would seem far above
  // their 2.5 m/s limit.
  CoreSettings settings = measured_period_settings();
  settings.stall_limit = 0.004;
  CoreHarness h(kPaperStart, MachineConfig{}, settings);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, 0.4, Profile::sine_ramp)));
  h.ticks(400);  // mid-move, at its fastest
  ASSERT_EQ(h.core->state(), CoreState::moving);
  stall(h, 7);
  for (int i = 0; i < 8; ++i) {
    h.ticks(1);
    EXPECT_EQ(h.core->fault(), FaultCode::none) << "tick " << i << " after the gap";
  }
  const TelemetrySample& s = h.core->last_sample();
  const PoseRate truth = h.drives.plant().velocity();
  EXPECT_NEAR(s.measured_velocity[0], truth.x(), 0.05 * std::abs(truth.x()) + 0.01);
  EXPECT_NEAR(s.measured_velocity[1], truth.y(), 0.05 * std::abs(truth.y()) + 0.01);
}

TEST(CoreSafety, ATickWhoseWorkEndsPastTheNextGridInstantIsAnOverrun) {
  CoreHarness h;
  h.ticks(5);
  const std::uint64_t before = h.core->statistics().summary().overruns;
  TickTiming t;
  t.wake_ns = monotonic_ns() - 600'000;  // woke on time, 600 µs ago: its work ends late
  t.period_ns = h.period_ns;
  h.core->tick(t);
  EXPECT_EQ(h.core->statistics().summary().overruns, before + 1);
}

// --------------------------------------------------------------- shutdown ---

TEST(CoreSafety, AShutdownDuringAMoveStopsAlongThePathThenTurnsTheDrivesOff) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, 3.0, Profile::sine_ramp)));
  h.ticks(2000);
  ASSERT_GT(nacelle_speed(h.core->last_sample()), 0.05);
  h.core->begin_shutdown("stop signal");
  EXPECT_TRUE(h.core->shutting_down());
  EXPECT_FALSE(h.core->shutdown_complete());
  auto r = h.send(Command::make(CommandKind::enable));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, RejectReason::shutting_down);
  int ticks = 0;
  double speed_when_off = -1.0, previous_speed = 0.0;
  while (!h.core->shutdown_complete() && ticks < 4000) {
    previous_speed = nacelle_speed(h.core->last_sample());
    h.ticks(1);
    ++ticks;
    if (speed_when_off < 0.0 && (h.core->last_sample().flags & kDrivesEnabled) == 0)
      speed_when_off = previous_speed;
  }
  EXPECT_TRUE(h.core->shutdown_complete());
  EXPECT_EQ(h.core->state(), CoreState::disabled);
  EXPECT_EQ(h.core->fault(), FaultCode::none);
  EXPECT_GE(speed_when_off, 0.0);
  EXPECT_LT(speed_when_off, 0.01);
  EXPECT_LT(ticks * 0.0005, 0.3);
}

TEST(CoreSafety, AShutdownAtRestWithTheDrivesOffIsImmediate) {
  CoreHarness h;
  h.ticks(5);
  h.core->begin_shutdown("end of --duration");
  EXPECT_TRUE(h.core->shutdown_complete());
}

// ------------------------------------------------------------ drive guard ---

TEST(CoreSafety, TheDriveGuardWritesOnlyFiniteForcesWithinTheLimit) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  GuardedForces g = guard_drive_forces(DriveForces(10.0, nan, 0.0, 0.0), 750.0);
  EXPECT_FALSE(g.finite);
  EXPECT_TRUE(g.forces.isZero(0.0));
  g = guard_drive_forces(DriveForces(10.0, -900.0, std::numeric_limits<double>::infinity(), 0.0),
                         750.0);
  EXPECT_FALSE(g.finite);
  g = guard_drive_forces(DriveForces(10.0, -900.0, 751.0, 0.0), 750.0);
  EXPECT_TRUE(g.finite);
  EXPECT_TRUE(g.clamped);
  EXPECT_EQ(g.forces, DriveForces(10.0, -750.0, 750.0, 0.0));
  g = guard_drive_forces(DriveForces(10.0, -750.0, 0.0, 1.0), 750.0);
  EXPECT_FALSE(g.clamped);
}

/// The simulated drives with a fault input an amplifier would raise.
class FaultyDrives : public DriveIo {
 public:
  explicit FaultyDrives(DriveIo& inner) : inner_(inner) {}
  DriveReadout read() override {
    DriveReadout r = inner_.read();
    if (fault) {
      r.ok = false;
      r.faults = 0x4;
    }
    return r;
  }
  void write(const DriveForces& f) override { inner_.write(f); }
  void set_enabled(bool e) override { inner_.set_enabled(e); }
  const char* name() const override { return inner_.name(); }
  bool fault = true;

 private:
  DriveIo& inner_;
};

TEST(CoreSafety, EnableIsRefusedWhileTheDrivesReportAFault) {
  CoreHarness h;
  FaultyDrives drives(h.drives);
  h.core = std::make_unique<Core>(h.config, drives, h.shared->areas(), h.planner, h.log,
                                  CoreHarness::make_settings());
  h.ticks(5);
  const std::optional<CommandReply> r = h.send(Command::make(CommandKind::enable));
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->accepted);
  EXPECT_NE(r->message().find("drives report a fault"), std::string_view::npos) << r->message();
  EXPECT_EQ(h.core->state(), CoreState::disabled);
  drives.fault = false;
  h.ticks(2);
  EXPECT_TRUE(h.accepted(Command::make(CommandKind::enable)));
}

// ---------------------------------------------------------------- handover ---

TEST(CoreSafety, AHolderThatDetachesMidMoveWithoutHandingOverIsALostConsole) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, 3.0, Profile::sine_ramp)));
  h.ticks(1000);
  h.shared->client.handover.store(0);
  h.shared->client.token.store(0);
  h.tick();
  EXPECT_EQ(h.core->fault(), FaultCode::console_lost);
  EXPECT_EQ(h.core->state(), CoreState::stopping);
}

TEST(CoreSafety, AHolderThatHandsTheMoveOverLetsItFinish) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, 1.0, Profile::sine_ramp)));
  h.ticks(500);
  h.shared->client.handover.store(1);
  h.shared->client.token.store(0);
  for (int i = 0; i < 2000 && h.core->state() == CoreState::moving; ++i) h.tick();
  EXPECT_EQ(h.core->fault(), FaultCode::none);
  EXPECT_EQ(h.core->state(), CoreState::enabled);
  EXPECT_LT((h.desired() - kPaperEnd).norm(), 1e-9);
}

}  // namespace
}  // namespace archi
