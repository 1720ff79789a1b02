// Stopping, with real processes: a stop signal or the end of --duration is a controlled stop
// along the path, drives off at rest, exit 0 (stop category 1); a second signal cuts the
// drives at once; a client that lets go of the channel mid-motion is a lost console unless it
// hands the motion over; a stop cancels a pending plan check; a loop stall with the drives on
// latches. Each test prints what it measured ("[measured] ...") for the README's fault matrix.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <future>
#include <iostream>

#include "archi/trajectory/path.hpp"
#include "reliability_harness.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;
using test::collect;
using test::connect_when_up;
using test::default_config;
using test::kEnd;
using test::kStart;
using test::seconds_between;
using test::speed;
using test::start_core;
using test::unique_shm_name;
using test::wait_status;

bool drives_on(const TelemetrySample& s) { return (s.flags & kDrivesEnabled) != 0; }

/// Distance of the desired point from the line kStart → kEnd.
double off_path(const TelemetrySample& s) {
  const Eigen::Vector2d a = kStart.head<2>(), d = (kEnd.head<2>() - a).normalized();
  const Eigen::Vector2d p = Eigen::Vector2d(s.desired[0], s.desired[1]) - a;
  return std::abs(d.x() * p.y() - d.y() * p.x());
}

/// What a stop did, from the telemetry after `from_ns`.
struct StopRecord {
  double speed_at_start = 0.0;  ///< m/s when the stop was asked for
  double speed_at_off = -1.0;   ///< m/s at the last tick with the drives on
  double distance = 0.0;        ///< m travelled from the request to the drives going off
  double time_to_off = -1.0;    ///< s from the request to the first tick with the drives off
  double off_path = 0.0;        ///< m, largest distance of the setpoint from the path
  bool left_motion = false;     ///< a stopping state was seen
};

StopRecord analyse(const std::vector<TelemetrySample>& samples, std::int64_t from_ns) {
  StopRecord r;
  const TelemetrySample* previous = nullptr;
  for (const TelemetrySample& s : samples) {
    if (s.time_ns < from_ns) {
      previous = &s;
      continue;
    }
    if (r.time_to_off < 0.0 && previous && drives_on(*previous) && r.speed_at_start == 0.0)
      r.speed_at_start = speed(*previous);
    if (s.state == CoreState::stopping) r.left_motion = true;
    if (r.time_to_off < 0.0) {
      r.off_path = std::max(r.off_path, off_path(s));
      if (previous)
        r.distance += std::hypot(s.measured[0] - previous->measured[0],
                                 s.measured[1] - previous->measured[1]);
      if (!drives_on(s)) {
        r.time_to_off = seconds_between(from_ns, s.time_ns);
        r.speed_at_off = previous ? speed(*previous) : 0.0;
      }
    }
    previous = &s;
  }
  return r;
}

/// Enables and starts a `duration` s move kStart → kEnd, then waits until the nacelle moves
/// at `speed` m/s.
void start_move(CoreClient& c, double duration, double speed) {
  ASSERT_TRUE(c.enable().accepted);
  const CommandReply r = c.move_to(kEnd, duration, Profile::sine_ramp);
  ASSERT_TRUE(r.accepted) << r.message();
  ASSERT_TRUE(wait_status(c, 3s, [&](const StatusSnapshot& s) {
    return std::hypot(s.velocity[0], s.velocity[1]) > speed;
  }));
}

/// Telemetry until the core process has exited (and everything it published is read).
std::vector<TelemetrySample> collect_until_exit(CoreClient& c, test::Process& core,
                                                std::optional<int>& exit_code,
                                                std::chrono::milliseconds limit) {
  std::vector<TelemetrySample> all;
  std::vector<TelemetrySample> batch(kTelemetryRingSize);
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    c.heartbeat();
    exit_code = core.wait(0ms);
    const TelemetryRead r = c.read_telemetry(batch);
    all.insert(all.end(), batch.begin(), batch.begin() + static_cast<std::ptrdiff_t>(r.count));
    if (exit_code && r.count == 0) break;  // exited, and nothing more to read
    std::this_thread::sleep_for(5ms);
  }
  return all;
}

/// `along_line`: the motion was the move kStart → kEnd, so the stop must keep to that line.
void expect_controlled_stop(const StopRecord& r, const char* what, bool along_line = true) {
  std::cout << "[measured] " << what << ": from " << r.speed_at_start << " m/s, drives off after "
            << r.time_to_off * 1e3 << " ms and " << r.distance * 1e3 << " mm along the path, at "
            << r.speed_at_off * 1e3 << " mm/s; setpoint off the path by at most "
            << r.off_path * 1e6 << " µm\n";
  EXPECT_GT(r.speed_at_start, 0.05) << "the machine was not moving when the stop was asked for";
  EXPECT_TRUE(r.left_motion) << "no controlled stop (the drives were cut at speed)";
  EXPECT_GE(r.time_to_off, 0.0) << "the drives never went off";
  EXPECT_LT(r.speed_at_off, 0.01) << "the drives went off at speed";
  if (along_line) {
    EXPECT_LT(r.off_path, 1e-6) << "the stop left the path";
  }
}

TEST(Stopping, SigtermDuringAMoveStopsAlongThePathThenDrivesOffThenExitsZero) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", default_config()});
  CoreClient c = connect_when_up(shm);
  start_move(c, 0.8, 0.5);
  const std::int64_t signalled = monotonic_ns();
  core->kill(SIGTERM);
  std::optional<int> rc;
  const auto samples = collect_until_exit(c, *core, rc, 3000ms);
  ASSERT_TRUE(rc) << "still running 3 s after SIGTERM";
  EXPECT_EQ(*rc, 0) << core->output();
  const StopRecord r = analyse(samples, signalled);
  expect_controlled_stop(r, "SIGTERM during a move");
  std::cout << "[measured] SIGTERM: exit " << *rc << " after "
            << seconds_between(signalled, monotonic_ns()) * 1e3 << " ms at most\n";
  EXPECT_LT(r.time_to_off, 1.0) << "within the stop timeout";
}

TEST(Stopping, SigintDuringAJogStopsThenDrivesOffThenExitsZero) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", default_config()});
  CoreClient c = connect_when_up(shm);
  ASSERT_TRUE(c.enable().accepted);
  ASSERT_TRUE(c.jog(PoseRate(0.1, 0, 0), kMaxJogLease).accepted);
  ASSERT_TRUE(wait_status(c, 2s, [&](const StatusSnapshot& s) {
    c.jog(PoseRate(0.1, 0, 0), kMaxJogLease);
    return s.velocity[0] > 0.09;
  }));
  c.skip_telemetry();
  const std::int64_t signalled = monotonic_ns();
  core->kill(SIGINT);
  std::optional<int> rc;
  const auto samples = collect_until_exit(c, *core, rc, 3000ms);
  ASSERT_TRUE(rc);
  EXPECT_EQ(*rc, 0) << core->output();
  expect_controlled_stop(analyse(samples, signalled), "SIGINT during a jog", false);
}

TEST(Stopping, TheEndOfDurationIsAControlledStop) {
  const std::string shm = unique_shm_name();
  // --duration counts from the core's start: 3 s leaves room for a slow start (a sanitizer on
  // a loaded machine took over 1.5 s to reach the speed), and the 4 s move still cruises then.
  auto core = start_core(shm, {"--config", default_config(), "--duration", "3.0"});
  CoreClient c = connect_when_up(shm);
  start_move(c, 4.0, 0.1);
  c.skip_telemetry();
  std::optional<int> rc;
  const auto samples = collect_until_exit(c, *core, rc, 4000ms);
  ASSERT_TRUE(rc);
  EXPECT_EQ(*rc, 0) << core->output();
  // The stop starts at the first stopping sample.
  std::int64_t from = 0;
  for (const auto& s : samples)
    if (!from && s.state == CoreState::stopping) from = s.time_ns - 1;
  ASSERT_NE(from, 0) << "no controlled stop at the end of --duration";
  expect_controlled_stop(analyse(samples, from), "end of --duration during a move");
}

TEST(Stopping, ASecondSignalDuringTheStopCutsTheDrivesAtOnce) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", default_config()});
  CoreClient c = connect_when_up(shm);
  start_move(c, 3.0, 0.1);
  c.skip_telemetry();
  core->kill(SIGTERM);
  ASSERT_TRUE(
      wait_status(c, 1s, [](const StatusSnapshot& s) { return s.state == CoreState::stopping; }));
  const std::int64_t second = monotonic_ns();
  core->kill(SIGTERM);
  std::optional<int> rc;
  const auto samples = collect_until_exit(c, *core, rc, 3000ms);
  ASSERT_TRUE(rc);
  EXPECT_EQ(*rc, 0);
  EXPECT_NE(core->output().find("second stop signal"), std::string::npos) << core->output();
  // The last samples: still moving, drives on until the end (the final status has them off).
  ASSERT_FALSE(samples.empty());
  const TelemetrySample& last = samples.back();
  std::cout << "[measured] second SIGTERM: the loop ended after "
            << seconds_between(second, last.time_ns) * 1e3 << " ms at " << speed(last) << " m/s\n";
  EXPECT_GT(speed(last), 0.05) << "the machine had already stopped: the second signal cut nothing";
  EXPECT_LT(seconds_between(second, last.time_ns), 0.05);
}

// ------------------------------------------------------------- detaching ---

TEST(Stopping, AClientThatLetsGoOfTheChannelMidMoveIsALostConsole) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", default_config()});
  CoreClient watcher = connect_when_up(shm);
  std::int64_t detached = 0;
  {
    CoreClient mover = CoreClient::connect(shm);
    watcher.skip_telemetry();
    start_move(mover, 0.8, 0.5);
    detached = monotonic_ns();
  }  // destroyed: detach() without handing the motion over
  int rest = 0;
  const auto samples = collect(watcher, 3000ms, [&](const TelemetrySample& s) {
    return s.state == CoreState::fault && speed(s) < 0.005 && ++rest > 20;
  });
  const StopRecord r = analyse(samples, detached);
  expect_controlled_stop(r, "client detached mid-move");
  const StatusSnapshot st = watcher.status();
  EXPECT_EQ(st.fault, FaultCode::console_lost) << st.fault_message();
  EXPECT_NE(st.fault_message().find("without handing the motion over"), std::string_view::npos)
      << st.fault_message();
  EXPECT_LT(r.time_to_off, 0.5) << "seen at the detach, not only after the heartbeat timeout";
}

TEST(Stopping, ArchiCtlMoveNoWaitHandsTheMoveOverAndItFinishes) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", default_config()});
  CoreClient watcher = connect_when_up(shm);
  ASSERT_EQ(test::ctl(shm, {"enable"}).first, 0);
  const auto [rc, out] =
      test::ctl(shm, {"move", "--to", "1.35,-0.65,0", "--duration", "1.0", "--no-wait"});
  ASSERT_EQ(rc, 0) << out;
  const bool done = wait_status(watcher, 3s, [](const StatusSnapshot& s) {
    return s.state == CoreState::enabled && s.client_pid == 0;
  });
  const StatusSnapshot st = watcher.status();
  ASSERT_TRUE(done) << state_name(st.state) << ", fault " << fault_name(st.fault) << ": "
                    << st.fault_message() << ", client " << st.client_pid << "\n"
                    << core->output();
  EXPECT_EQ(st.fault, FaultCode::none) << st.fault_message();
  EXPECT_NEAR(st.setpoint[0], 1.35, 1e-6);
  EXPECT_NEAR(st.setpoint[1], -0.65, 1e-6);
}

// ------------------------------------------------------------ plan checks ---

TEST(Stopping, AnEstopCancelsThePlanCheckOfALongMove) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", default_config()});
  CoreClient mover = connect_when_up(shm);
  CoreClient stopper = CoreClient::connect(shm);
  ASSERT_TRUE(mover.enable().accepted);
  const Pose target(1.3, -0.6, radians(60.0));
  const std::int64_t sent = monotonic_ns();
  auto reply = std::async(std::launch::async,
                          [&] { return mover.move_to(target, 600.0, Profile::sine_ramp); });
  std::this_thread::sleep_for(100ms);  // the core is checking (600 s of motion take seconds)
  ASSERT_EQ(reply.wait_for(0ms), std::future_status::timeout)
      << "the check was over before the e-stop";
  const std::int64_t stopped = monotonic_ns();
  stopper.request_estop();
  const CommandReply r = reply.get();
  const std::int64_t answered = monotonic_ns();
  std::cout << "[measured] e-stop during the plan check of a 600 s move: answered "
            << seconds_between(stopped, answered) * 1e3 << " ms after the e-stop ("
            << seconds_between(sent, answered) * 1e3 << " ms after the move was sent)\n";
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, RejectReason::plan_cancelled) << r.message();
  // The reply is written during the tick, the status at its end: wait for that status.
  EXPECT_TRUE(
      wait_status(stopper, 1s, [](const StatusSnapshot& s) { return s.fault == FaultCode::estop; }))
      << "fault " << fault_name(stopper.status().fault);
  EXPECT_NE(stopper.status().state, CoreState::moving);
}

// ----------------------------------------------------------------- stalls ---

TEST(Stopping, ALoopStallWithTheDrivesOnLatchesWithItsLength) {
  // The supervision asked for on the simulated plant (which waits for the loop, so it is off
  // there by default), with a limit above what this shared machine's scheduler does anyway.
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", default_config(), "--stall-limit-ms", "100"});
  CoreClient c = connect_when_up(shm);
  ASSERT_TRUE(c.enable().accepted);
  ASSERT_TRUE(wait_status(c, 1s, [](const StatusSnapshot& s) { return s.drives_enabled; }));
  core->kill(SIGSTOP);
  std::this_thread::sleep_for(300ms);  // the stall being measured
  core->kill(SIGCONT);
  ASSERT_TRUE(wait_status(c, 2s, [](const StatusSnapshot& s) {
    return s.fault == FaultCode::loop_stalled && !s.drives_enabled;
  })) << c.status().fault_message();
  const StatusSnapshot st = c.status();
  std::cout << "[measured] core SIGSTOPped 300 ms while holding: " << st.fault_message() << "\n";
  EXPECT_EQ(st.state, CoreState::fault);
  EXPECT_NE(st.fault_message().find("ms between two ticks"), std::string_view::npos)
      << st.fault_message();
}

}  // namespace
}  // namespace archi
