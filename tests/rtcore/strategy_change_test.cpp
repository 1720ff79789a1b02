// Strategy (and preload) changes during a move or a program, tick by tick against the
// simulated plant: the change is a new context, so the rest of the motion is checked under it
// first; accepted, it is selected at the tick of the verdict and blends over strategy_blend_s
// without a force step; refused, the reply names the drive and the force and nothing changes;
// a stop cancels the check; a motion that ends before the verdict takes the change as at rest.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "archi/motion/plan_check.hpp"
#include "archi/trajectory/path.hpp"
#include "core_harness.hpp"

namespace archi {
namespace {

using test::CoreHarness;
using test::kPaperEnd;
using test::kPaperStart;
using test::push;
using test::replies_for;
using test::reply_to;
using test::tick_until_reply;

constexpr double kMove = 0.4;  ///< s: the paper's move

/// The largest tick-to-tick change of any drive force (N) over `samples`.
double largest_force_step(const std::vector<TelemetrySample>& samples) {
  double step = 0.0;
  for (std::size_t k = 1; k < samples.size(); ++k)
    for (int i = 0; i < kDrives; ++i)
      step = std::max(step, std::abs(samples[k].drive_force[i] - samples[k - 1].drive_force[i]));
  return step;
}

/// Ticks to the end of the motion (at most `limit`), every sample kept.
std::vector<TelemetrySample> run_to_rest(CoreHarness& h, int limit = 4000) {
  std::vector<TelemetrySample> out;
  for (int i = 0; i < limit && h.core->state() == CoreState::moving; ++i) {
    h.ticks(1);
    out.push_back(h.core->last_sample());
  }
  return out;
}

/// A machine whose drives are just strong enough for the paper's move under the infinity
/// strategy as the plan check sees it (the Euclidean and two-arm strategies need more).
MachineConfig weak_drives() {
  MachineConfig config;
  const PlanVerdict need =
      check_plan(config.machine, config.control, line_segment(kPaperStart, kPaperEnd, kMove));
  EXPECT_TRUE(need.ok) << need.reason;
  config.machine.limits.drive_force = 1.03 * std::max(need.peak_drive_force, need.peak_ramp_force);
  return config;
}

TEST(StrategyChange, DuringAMoveTheRestIsCheckedThenTheStrategySwitchesAtOneTickWithoutAForceStep) {
  // The same move twice, tick for tick: without a change, and with a change to Euclidean
  // 100 ms in.
  constexpr int kChangeAt = 200;  // ticks into the move
  std::vector<TelemetrySample> baseline;
  {
    CoreHarness h;
    ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
    ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, kMove, Profile::sine_ramp)));
    baseline.push_back(h.core->last_sample());
    for (int i = 0; i < kChangeAt + 1; ++i) {
      h.ticks(1);
      baseline.push_back(h.core->last_sample());
    }
    h.planner.serve_once();  // as below: nothing queued
    h.ticks(1);
    baseline.push_back(h.core->last_sample());
    const std::vector<TelemetrySample> rest = run_to_rest(h);
    baseline.insert(baseline.end(), rest.begin(), rest.end());
  }
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, kMove, Profile::sine_ramp)));
  std::vector<TelemetrySample> samples{h.core->last_sample()};
  for (int i = 0; i < kChangeAt; ++i) {
    h.ticks(1);
    samples.push_back(h.core->last_sample());
  }
  const std::uint32_t change = push(h, Command::select_strategy(Strategy::min_euclidean, 0.0));
  h.tick(false);  // the rest of the move is queued for its check, not served yet
  samples.push_back(h.core->last_sample());
  ASSERT_FALSE(reply_to(h, change)) << "answered before the rest of the move was checked";
  EXPECT_EQ(h.core->last_sample().strategy, Strategy::min_infinity) << "changed before its check";
  const auto check_started = std::chrono::steady_clock::now();
  h.planner.serve_once();
  const double check_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - check_started)
          .count();
  std::printf(
      "[measured] check of the rest of the paper's move (%.0f ms of it) under Euclidean: %.2f ms\n",
      (kMove - (kChangeAt + 1) * 0.0005) * 1e3, check_ms);
  h.ticks(1);
  samples.push_back(h.core->last_sample());
  const std::optional<CommandReply> r = reply_to(h, change);
  ASSERT_TRUE(r) << "no reply in the tick after the check";
  EXPECT_TRUE(r->accepted) << r->message();
  EXPECT_NE(r->message().find("during the move"), std::string_view::npos) << r->message();
  // The reply's tick is the first whose telemetry shows the new strategy.
  const std::size_t switched = samples.size() - 1;
  EXPECT_EQ(samples[switched].strategy, Strategy::min_euclidean);
  EXPECT_EQ(samples[switched - 1].strategy, Strategy::min_infinity);
  EXPECT_EQ(samples[switched].state, CoreState::moving);
  const std::vector<TelemetrySample> rest = run_to_rest(h);
  samples.insert(samples.end(), rest.begin(), rest.end());
  int switches = 0;
  for (std::size_t k = 1; k < samples.size(); ++k)
    switches += samples[k].strategy != samples[k - 1].strategy;
  EXPECT_EQ(switches, 1);
  ASSERT_EQ(samples.size(), baseline.size());

  // Over the blend (and 10 ms either side), tick-to-tick force steps against those of the
  // same ticks without a change. The half-cosine blend adds at most π/2 · dt / blend ·
  // |F_euclidean − F_infinity| a tick; |F_euclidean − F_infinity| is what separates the two
  // runs once the blend is over.
  const int blend_ticks =
      static_cast<int>(std::lround(h.config.control.strategy_blend_time / 0.0005));
  const std::size_t from = switched - 20,
                    to = std::min(samples.size() - 1, switched + blend_ticks + 20);
  double step_with = 0.0, step_without = 0.0, apart = 0.0;
  for (std::size_t k = from; k <= to; ++k)
    for (int i = 0; i < kDrives; ++i) {
      step_with =
          std::max(step_with, std::abs(samples[k].drive_force[i] - samples[k - 1].drive_force[i]));
      step_without = std::max(
          step_without, std::abs(baseline[k].drive_force[i] - baseline[k - 1].drive_force[i]));
    }
  for (std::size_t k = switched + blend_ticks; k < samples.size() && k < baseline.size(); ++k)
    for (int i = 0; i < kDrives; ++i)
      apart = std::max(apart, std::abs(samples[k].drive_force[i] - baseline[k].drive_force[i]));
  const double allowance = kPi / 2.0 / blend_ticks * apart;
  std::printf(
      "[measured] paper move, infinity → Euclidean 100 ms in: largest tick-to-tick force step over "
      "the "
      "blend %.3f N (%.3f N without the change; the strategies %.1f N apart, the blend may add "
      "%.3f N); "
      "whole move %.2f N (%.2f N)\n",
      step_with, step_without, apart, allowance, largest_force_step(samples),
      largest_force_step(baseline));
  EXPECT_GT(apart, 5.0) << "the two strategies barely differ here: the test says nothing";
  EXPECT_LE(step_with, step_without + allowance + 0.1);
  EXPECT_LE(largest_force_step(samples), largest_force_step(baseline) + allowance + 0.1);
  EXPECT_EQ(h.core->state(), CoreState::enabled);
  EXPECT_EQ(h.core->fault(), FaultCode::none);
  EXPECT_EQ(h.core->last_sample().strategy, Strategy::min_euclidean);
}

TEST(StrategyChange, ARestOfTheMoveTooStrongForTheDrivesIsRefusedNamingTheDriveAndForce) {
  CoreHarness h(kPaperStart, weak_drives());
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  const std::optional<CommandReply> move =
      h.send(Command::move(kPaperEnd, kMove, Profile::sine_ramp));
  ASSERT_TRUE(move && move->accepted) << (move ? move->message() : "no reply");
  h.ticks(100);
  const std::optional<CommandReply> r = h.send(Command::select_strategy(Strategy::two_arm, 50.0));
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->accepted);
  EXPECT_EQ(r->reason, RejectReason::drive_force) << r->message();
  EXPECT_NE(r->message().find("two-arm: drive "), std::string_view::npos) << r->message();
  EXPECT_NE(r->message().find(" N (limit "), std::string_view::npos) << r->message();
  EXPECT_NE(r->message().find("strategy unchanged"), std::string_view::npos) << r->message();
  std::printf("[measured] two-arm P = 50 N refused mid-move: %s\n",
              std::string(r->message()).c_str());
  EXPECT_EQ(h.core->last_sample().strategy, Strategy::min_infinity);
  EXPECT_EQ(h.core->state(), CoreState::moving);
  for (const TelemetrySample& s : run_to_rest(h)) EXPECT_EQ(s.strategy, Strategy::min_infinity);
  EXPECT_EQ(h.core->state(), CoreState::enabled);
  EXPECT_EQ(h.core->fault(), FaultCode::none);
  const StatusSnapshot st = h.shared->status.load();
  EXPECT_EQ(st.strategy, Strategy::min_infinity);
  EXPECT_EQ(st.preload, 0.0);
}

TEST(StrategyChange, InAProgramOnlyThePartAheadIsChecked) {
  // Segment 1 is the paper's move, too fast for weak drives under Euclidean; segment 2 goes
  // back slowly. During segment 1 the change is refused naming segment 1; during segment 2
  // it is accepted, since what already ran is not checked again.
  const MachineConfig config = weak_drives();
  const Segment fast = line_segment(kPaperStart, kPaperEnd, kMove);
  const Segment slow = line_segment(kPaperEnd, kPaperStart, 3.0);
  const Segment both[] = {fast, slow};
  ControlSettings euclidean = config.control;
  euclidean.strategy = Strategy::min_euclidean;
  ASSERT_FALSE(check_plan(config.machine, euclidean, std::span<const Segment>(both)).ok)
      << "the whole program must fail under Euclidean for this test to mean anything";
  CoreHarness h(kPaperStart, config);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_begin)));
  ASSERT_TRUE(h.accepted(Command::program_segment(fast)));
  ASSERT_TRUE(h.accepted(Command::program_segment(slow)));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_commit)));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_start)));
  h.ticks(100);
  const std::optional<CommandReply> early =
      h.send(Command::select_strategy(Strategy::min_euclidean, 0.0));
  ASSERT_TRUE(early);
  EXPECT_FALSE(early->accepted);
  EXPECT_NE(early->message().find("segment 1 at"), std::string_view::npos) << early->message();
  EXPECT_EQ(h.core->last_sample().strategy, Strategy::min_infinity);
  h.ticks(static_cast<int>(kMove / 0.0005) + 200);  // well into segment 2
  ASSERT_EQ(h.shared->status.load().program_segment, 1);
  const std::optional<CommandReply> late =
      h.send(Command::select_strategy(Strategy::min_euclidean, 0.0));
  ASSERT_TRUE(late);
  EXPECT_TRUE(late->accepted) << late->message();
  EXPECT_NE(late->message().find("during the program"), std::string_view::npos) << late->message();
  EXPECT_EQ(h.core->last_sample().strategy, Strategy::min_euclidean);
  EXPECT_EQ(h.core->state(), CoreState::moving);
  double peak = 0.0;
  for (const TelemetrySample& s : run_to_rest(h, 10000))
    for (double f : s.drive_force) peak = std::max(peak, std::abs(f));
  EXPECT_LE(peak, config.machine.limits.drive_force);
  EXPECT_EQ(h.core->state(), CoreState::enabled);
  EXPECT_EQ(h.core->fault(), FaultCode::none);
}

TEST(StrategyChange, WhileItsCheckIsPendingOtherPlanDependentCommandsWaitAndAStopCancelsIt) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, 2.0, Profile::sine_ramp)));
  h.ticks(100);
  const std::uint32_t change = push(h, Command::select_strategy(Strategy::min_euclidean, 0.0));
  h.tick(false);
  const std::uint32_t again = push(h, Command::select_strategy(Strategy::two_arm, 50.0));
  const std::optional<CommandReply> refused = tick_until_reply(h, again);
  ASSERT_TRUE(refused);
  EXPECT_FALSE(refused->accepted);
  EXPECT_NE(refused->message().find("plan check is in progress"), std::string_view::npos)
      << refused->message();
  h.shared->client.estop_requests.fetch_add(1);
  h.tick(false);
  const std::optional<CommandReply> cancelled = reply_to(h, change);
  ASSERT_TRUE(cancelled) << "the pending change was not answered in the tick of the e-stop";
  EXPECT_FALSE(cancelled->accepted);
  EXPECT_EQ(cancelled->reason, RejectReason::plan_cancelled) << cancelled->message();
  h.planner.serve_once();  // the check's late result changes nothing and is not answered twice
  for (int i = 0; i < 20; ++i) h.tick(false);
  EXPECT_EQ(replies_for(h, change).size(), 1u);
  EXPECT_EQ(h.core->last_sample().strategy, Strategy::min_infinity);
  EXPECT_EQ(h.core->fault(), FaultCode::estop);
}

TEST(StrategyChange, AMotionThatEndsBeforeTheVerdictTakesTheChangeAsAtRest) {
  CoreHarness h(kPaperStart, weak_drives());
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, kMove, Profile::sine_ramp)));
  h.ticks(100);
  // Refused for the rest of this move (weak drives), but the move ends before the verdict.
  const std::uint32_t change = push(h, Command::select_strategy(Strategy::two_arm, 50.0));
  for (int i = 0; i < 2000 && h.core->state() == CoreState::moving; ++i) {
    h.heartbeat();
    h.tick(false);
  }
  ASSERT_EQ(h.core->state(), CoreState::enabled);
  ASSERT_FALSE(reply_to(h, change));
  // Nor can a move start or a program be loaded meanwhile: the strategy they would be checked
  // under is not settled.
  h.serve_planner = false;
  EXPECT_FALSE(h.accepted(Command::move(kPaperStart, 2.0, Profile::sine_ramp)));
  EXPECT_FALSE(h.accepted(Command::make(CommandKind::program_begin)));
  h.planner.serve_once();
  const std::optional<CommandReply> r = tick_until_reply(h, change);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->accepted) << r->message();
  EXPECT_NE(r->message().find("at rest"), std::string_view::npos) << r->message();
  EXPECT_EQ(h.core->last_sample().strategy, Strategy::two_arm);
  EXPECT_EQ(h.shared->status.load().preload, 50.0);
}

TEST(StrategyChange, AtRestAndWhileJoggingTheChangeIsImmediate) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  const std::uint32_t at_rest = push(h, Command::select_strategy(Strategy::min_euclidean, 0.0));
  h.tick(false);  // no plan check: answered in the tick that read it
  const std::optional<CommandReply> r = reply_to(h, at_rest);
  ASSERT_TRUE(r && r->accepted) << (r ? r->message() : "no reply in the tick");
  EXPECT_EQ(h.core->last_sample().strategy, Strategy::min_euclidean);
  ASSERT_TRUE(h.accepted(Command::jog(PoseRate(0.05, 0.0, 0.0), 0.15)));
  ASSERT_EQ(h.core->state(), CoreState::jogging);
  const std::uint32_t jogging = push(h, Command::select_strategy(Strategy::two_arm, 20.0));
  h.tick(false);
  const std::optional<CommandReply> j = reply_to(h, jogging);
  ASSERT_TRUE(j && j->accepted) << (j ? j->message() : "no reply in the tick");
  EXPECT_EQ(h.core->last_sample().strategy, Strategy::two_arm);
}

}  // namespace
}  // namespace archi
