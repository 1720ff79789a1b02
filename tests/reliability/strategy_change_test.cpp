// Strategy changes during motion, with real processes: `archi-ctl move --no-wait` then
// `archi-ctl strategy two-arm --preload 40` is accepted and switches at one tick without a
// force step beyond what the blend allows; on weak drives a change whose rest of the move would
// exceed the limit is refused naming the drive and the force, and nothing changes; in a program, a
// change in the second segment is checked against what is left, not against what ran. Each test
// prints what it measured ("[measured] ...").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <thread>

#include "archi/config/machine_config.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/trajectory/path.hpp"
#include "reliability_harness.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;
using test::collect;
using test::connect_when_up;
using test::holding;
using test::kEnd;
using test::kStart;
using test::record_motion;
using test::start_core;
using test::unique_shm_name;
using test::wait_status;

constexpr double kPeriod = 0.0005;  ///< s, the core's tick

std::string default_config() { return ARCHI_SOURCE_DIR "/resources/archi.toml"; }

/// The samples of one motion: from the first tick moving to the first tick holding after it.
std::vector<TelemetrySample> motion_of(const std::vector<TelemetrySample>& all) {
  std::vector<TelemetrySample> out;
  for (const TelemetrySample& s : all) {
    if (s.state == CoreState::moving)
      out.push_back(s);
    else if (!out.empty())
      break;
  }
  return out;
}

/// Ticks over which drive forces are averaged: the encoder's 1 µm steps make the PD's force
/// jitter by up to 4 N from one tick to the next, and the jitter differs between runs; the
/// mean over 10 ms removes it and keeps a switch's jump whole.
constexpr std::size_t kWindow = 20;

/// Drive i's force averaged over the kWindow ticks ending at `k`.
double mean_force(const std::vector<TelemetrySample>& s, std::size_t k, int i) {
  double sum = 0.0;
  for (std::size_t j = 0; j < kWindow; ++j) sum += s[k - j].drive_force[i];
  return sum / static_cast<double>(kWindow);
}

/// The largest change of a drive's mean force, the window ending at `k` against the one
/// before it.
double change_of(const std::vector<TelemetrySample>& s, std::size_t k) {
  double change = 0.0;
  for (int i = 0; i < kDrives; ++i)
    change = std::max(change, std::abs(mean_force(s, k, i) - mean_force(s, k - kWindow, i)));
  return change;
}

/// Drive force limit just above what the paper's move in `duration` needs under the infinity
/// strategy as the plan check sees it, for the compiled-in machine.
double weak_limit(double duration) {
  const MachineConfig config;
  const PlanVerdict need =
      check_plan(config.machine, config.control, line_segment(kStart, kEnd, duration));
  EXPECT_TRUE(need.ok) << need.reason;
  return std::ceil(1.03 * std::max(need.peak_drive_force, need.peak_ramp_force));
}

TEST(StrategyChange, ArchiCtlStrategyDuringAMoveSwitchesAtOneTickWithoutAForceStep) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", default_config()});
  CoreClient watcher = connect_when_up(shm);
  ASSERT_EQ(test::ctl(shm, {"enable"}).first, 0);
  const std::vector<std::string> there{"move", "--to", "1.35,-0.65,0", "--duration", "1.0"};
  const std::vector<std::string> back{"move", "--to", "0.95,-0.5,90", "--duration", "1.0"};
  // The move without a change, then back, then the same move with a change during it.
  const auto baseline =
      motion_of(record_motion(watcher, 4s, [&] { return test::ctl(shm, there); }));
  ASSERT_EQ(test::ctl(shm, back).first, 0);
  ASSERT_TRUE(wait_status(watcher, 2s, holding));
  std::pair<int, std::string> moved, changed;
  const auto samples = motion_of(record_motion(watcher, 4s, [&] {
    std::vector<std::string> no_wait = there;
    no_wait.push_back("--no-wait");
    moved = test::ctl(shm, no_wait);
    // Into the move by a tenth of it, whatever the machine's speed: the comparison below
    // needs ticks before the switch.
    std::this_thread::sleep_for(100ms);
    changed = test::ctl(shm, {"strategy", "two-arm", "--preload", "40"});
    return 0;
  }));
  ASSERT_EQ(moved.first, 0) << moved.second;
  ASSERT_EQ(changed.first, 0) << changed.second;
  EXPECT_NE(changed.second.find("during the move"), std::string::npos) << changed.second;
  // The same move once more, all of it under the strategy changed to: after the blend the
  // forces follow that strategy, whose own changes may be larger than the first's.
  ASSERT_EQ(test::ctl(shm, back).first, 0);
  ASSERT_TRUE(wait_status(watcher, 2s, holding));
  const auto two_arm = motion_of(record_motion(watcher, 4s, [&] { return test::ctl(shm, there); }));
  ASSERT_GT(baseline.size(), 1900u);
  ASSERT_EQ(samples.size(), baseline.size()) << "the same move, tick for tick";
  ASSERT_EQ(two_arm.size(), baseline.size()) << "the same move, tick for tick";
  EXPECT_EQ(samples.front().strategy, Strategy::min_infinity);
  EXPECT_EQ(samples.back().strategy, Strategy::two_arm);
  std::size_t switched = 0;
  int switches = 0;
  for (std::size_t k = 1; k < samples.size(); ++k)
    if (samples[k].strategy != samples[k - 1].strategy) {
      ++switches;
      switched = k;
    }
  EXPECT_EQ(switches, 1) << "the strategy shown in telemetry changes at one tick";
  ASSERT_GT(switched, 2 * kWindow);
  const int blend_ticks =
      static_cast<int>(std::lround(ControlSettings{}.strategy_blend_time / kPeriod));
  const std::size_t to = std::min(samples.size() - 1, switched + blend_ticks + 2 * kWindow);
  double with = 0.0, without = 0.0, apart = 0.0;
  for (std::size_t k = switched; k <= to; ++k) {
    with = std::max(with, change_of(samples, k));
    without = std::max({without, change_of(baseline, k), change_of(two_arm, k)});
  }
  // How far apart the two strategies are over the blend: what a switch without it would jump.
  for (std::size_t k = switched; k <= to; ++k)
    for (int i = 0; i < kDrives; ++i)
      apart = std::max(apart, std::abs(mean_force(two_arm, k, i) - mean_force(baseline, k, i)));
  // The blend's raised cosine moves the forces by at most π/2 · apart / blend_ticks per tick.
  const double allowance = kPi / 2.0 / blend_ticks * apart * static_cast<double>(kWindow);
  std::cout << "[measured] archi-ctl strategy two-arm --preload 40 "
            << (static_cast<double>(switched) * kPeriod * 1e3)
            << " ms into a 1 s move: largest change of a drive's 10 ms mean force in 10 ms over "
            << "the blend " << with << " N (" << without
            << " N in the same ticks under either strategy alone); the strategies " << apart
            << " N apart, the blend may add " << allowance << " N; reply: " << changed.second;
  // A switch without the blend moves the mean by about `apart` within one window. The
  // tracking differs a little between the runs (other ticks under a sanitizer): a tenth of
  // `apart` for it.
  EXPECT_LE(with, without + allowance + 0.1 * apart);
  const StatusSnapshot st = watcher.status();
  EXPECT_EQ(st.fault, FaultCode::none) << st.fault_message();
  EXPECT_EQ(st.strategy, Strategy::two_arm);
}

TEST(StrategyChange, OnWeakDrivesAChangeTheRestOfTheMoveCannotBearIsRefusedAndNothingChanges) {
  const double limit = weak_limit(0.4);
  const test::TempConfig weak("[drives]\nforce_limit_N = " + std::to_string(limit) + "\n");
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", weak.path()});
  CoreClient client = connect_when_up(shm);
  ASSERT_TRUE(client.enable().accepted);
  ASSERT_TRUE(wait_status(client, 2s, holding));
  client.skip_telemetry();
  const CommandReply move = client.move_to(kEnd, 0.4, Profile::sine_ramp);
  ASSERT_TRUE(move.accepted) << move.message();
  const CommandReply r = client.select_strategy(Strategy::two_arm, 50.0);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, RejectReason::drive_force) << r.message();
  EXPECT_NE(r.message().find("two-arm: drive "), std::string_view::npos) << r.message();
  EXPECT_NE(r.message().find(" N (limit "), std::string_view::npos) << r.message();
  std::cout << "[measured] " << limit
            << " N drives, two-arm P = 50 N asked during the paper's move: "
            << reject_reason_name(r.reason) << ": " << r.message() << "\n";
  // Until the move has ended (the samples while the core checked the move come first and
  // are holding ones: under a sanitizer that check takes many ticks).
  int settled = 0;
  bool moved = false;
  const auto samples = collect(client, 5s, [&](const TelemetrySample& s) {
    moved = moved || s.state == CoreState::moving;
    return moved && s.state == CoreState::enabled && ++settled > 20;
  });
  double peak = 0.0;
  for (const TelemetrySample& s : samples) {
    EXPECT_EQ(s.strategy, Strategy::min_infinity);
    for (double f : s.drive_force) peak = std::max(peak, std::abs(f));
  }
  const StatusSnapshot st = client.status();
  EXPECT_EQ(st.strategy, Strategy::min_infinity);
  EXPECT_EQ(st.preload, 0.0);
  EXPECT_EQ(st.state, CoreState::enabled);
  EXPECT_EQ(st.fault, FaultCode::none) << st.fault_message();
  EXPECT_NEAR(st.setpoint[0], kEnd.x(), 1e-6) << "the move ran to its end";
  EXPECT_LE(peak, limit);
}

TEST(StrategyChange, InTheSecondSegmentOfAProgramOnlyWhatIsLeftIsChecked) {
  // Segment 1: the paper's move, too fast for these drives under Euclidean; segment 2: back
  // slowly. A change during segment 1 is refused there; during segment 2 it is accepted.
  const double limit = weak_limit(0.4);
  const test::TempConfig weak("[drives]\nforce_limit_N = " + std::to_string(limit) + "\n");
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", weak.path()});
  CoreClient client = connect_when_up(shm);
  ASSERT_TRUE(client.enable().accepted);
  ASSERT_TRUE(wait_status(client, 2s, holding));
  const Segment program[] = {line_segment(kStart, kEnd, 0.4), line_segment(kEnd, kStart, 2.0)};
  const CommandReply loaded = client.send_program(program);
  ASSERT_TRUE(loaded.accepted) << loaded.message();
  client.skip_telemetry();
  ASSERT_TRUE(client.start_program().accepted);
  const CommandReply early = client.select_strategy(Strategy::min_euclidean);
  EXPECT_FALSE(early.accepted);
  EXPECT_EQ(early.reason, RejectReason::drive_force) << early.message();
  EXPECT_NE(early.message().find("segment 1 at"), std::string_view::npos) << early.message();
  std::vector<TelemetrySample> samples = collect(client, 2s, [](const TelemetrySample& s) {
    return s.desired_velocity[0] < -0.05;  // well on the way back: segment 2
  });
  ASSERT_TRUE(
      wait_status(client, 100ms, [](const StatusSnapshot& s) { return s.program_segment == 1; }));
  const CommandReply late = client.select_strategy(Strategy::min_euclidean);
  EXPECT_TRUE(late.accepted) << late.message();
  EXPECT_NE(late.message().find("during the program"), std::string_view::npos) << late.message();
  std::cout << "[measured] " << limit << " N drives, program of two segments: in segment 1 "
            << early.message() << "; in segment 2 " << late.message() << "\n";
  int settled = 0;
  const auto rest = collect(client, 4s, [&](const TelemetrySample& s) {
    return s.state == CoreState::enabled && ++settled > 20;
  });
  samples.insert(samples.end(), rest.begin(), rest.end());
  int switches = 0;
  double peak = 0.0;
  for (std::size_t k = 1; k < samples.size(); ++k) {
    if (samples[k].strategy != samples[k - 1].strategy) {
      ++switches;
      EXPECT_EQ(samples[k].state, CoreState::moving);
      EXPECT_LT(samples[k].desired_velocity[0], -0.05) << "switched before segment 2";
    }
    for (double f : samples[k].drive_force) peak = std::max(peak, std::abs(f));
  }
  EXPECT_EQ(switches, 1);
  EXPECT_LE(peak, limit);
  const StatusSnapshot st = client.status();
  EXPECT_EQ(st.strategy, Strategy::min_euclidean);
  EXPECT_EQ(st.fault, FaultCode::none) << st.fault_message();
  EXPECT_EQ(st.program, ProgramState::ready);
}

}  // namespace
}  // namespace archi
