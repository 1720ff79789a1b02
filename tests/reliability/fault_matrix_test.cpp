// The fault matrix with real processes: archi-rtcore --plant sim on its own segment, clients
// killed, the core frozen, telemetry left unread, a weak drive configuration, the workspace
// limits approached, e-stop in every state. Each test prints what it measured
// ("[measured] ...") for the fault matrix in the README; none asserts wall-clock speed
// beyond the protocol's own stated timeouts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "archi/config/machine_config.hpp"
#include "archi/model/workspace.hpp"
#include "archi/trajectory/path.hpp"
#include "reliability_harness.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;
using test::collect;
using test::connect_when_up;
using test::default_config;
using test::first_rest;
using test::ForkedClient;
using test::holding;
using test::idle;
using test::kEnd;
using test::kStart;
using test::seconds_between;
using test::speed;
using test::start_core;
using test::status_republished;
using test::unique_shm_name;
using test::wait_status;

Machine default_machine() { return load_machine_config(default_config()).machine; }

struct StopTimes {
  double to_stop = 0.0;  ///< s from the fault to the first sample out of the motion state
  double to_rest = 0.0;  ///< s from the fault to the nacelle at rest in `rest_state`
  TelemetrySample rest{};
};

/// Stop and rest instants after `fault_ns`, from telemetry collected by `watcher`.
StopTimes measure_stop(CoreClient& watcher, std::int64_t fault_ns, CoreState motion,
                       CoreState rest_state) {
  int rest_samples = 0;
  const auto samples = collect(watcher, 4000ms, [&](const TelemetrySample& s) {
    return s.state == rest_state && speed(s) < 0.005 && ++rest_samples > 50;
  });
  StopTimes t;
  std::int64_t stop_ns = 0;
  for (const auto& s : samples)
    if (!stop_ns && s.time_ns >= fault_ns && s.state != motion) stop_ns = s.time_ns;
  const auto rest = first_rest(samples, fault_ns, rest_state);
  EXPECT_NE(stop_ns, 0) << "never left " << state_name(motion);
  EXPECT_TRUE(rest) << "never at rest in " << state_name(rest_state);
  if (stop_ns) t.to_stop = seconds_between(fault_ns, stop_ns);
  if (rest) {
    t.to_rest = seconds_between(fault_ns, rest->time_ns);
    t.rest = *rest;
  }
  return t;
}

// ------------------------------------------------------------ console lost ---

TEST(FaultMatrix, ConsoleKilledDuringAJogStopsTheMachineAndLatches) {
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm, {"--config", default_config()});
  CoreClient watcher = connect_when_up(shm);
  // The child jogs +x at 0.1 m/s, renewing a 0.5 s lease every 10 ms, until it is killed.
  ForkedClient jogger(
      shm,
      [](CoreClient& c) {
        return c.enable().accepted && c.jog(PoseRate(0.1, 0, 0), kMaxJogLease).accepted;
      },
      [](CoreClient& c) { c.jog(PoseRate(0.1, 0, 0), kMaxJogLease); });
  ASSERT_TRUE(jogger.script_ok());
  // At the jog's speed (0.1 m/s), not just jogging.
  ASSERT_TRUE(wait_status(watcher, 2s,
                          [](const StatusSnapshot& s) {
                            return s.state == CoreState::jogging && s.velocity[0] > 0.095;
                          }))
      << "never jogged at 0.1 m/s: " << state_name(watcher.status().state);
  watcher.skip_telemetry();
  const std::int64_t killed = jogger.kill();
  const StopTimes t = measure_stop(watcher, killed, CoreState::jogging, CoreState::fault);
  std::cout << "[measured] console killed while jogging: stop began after " << t.to_stop * 1e3
            << " ms, at rest (drives off) after " << t.to_rest * 1e3 << " ms\n";
  EXPECT_GT(t.to_stop, 0.15) << "not before the console timeout";
  EXPECT_LT(t.to_rest, 0.6);  // timeout 200 ms + jog deceleration 50 ms + settling, with margin
  const StatusSnapshot st = watcher.status();
  EXPECT_EQ(st.state, CoreState::fault);
  EXPECT_EQ(st.fault, FaultCode::console_lost) << st.fault_message();
  EXPECT_FALSE(st.drives_enabled);
  EXPECT_NE(st.fault_message().find("jogging"), std::string_view::npos) << st.fault_message();
}

TEST(FaultMatrix, ConsoleKilledDuringAProgramStopsAlongThePathAndLatches) {
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm, {"--config", default_config()});
  CoreClient watcher = connect_when_up(shm);
  const Pose mid(1.15, -0.55, radians(45.0));
  const std::vector<Segment> program{line_segment(kStart, mid, 1.5), line_segment(mid, kEnd, 1.5)};
  ForkedClient runner(
      shm,
      [&](CoreClient& c) {
        if (!c.enable().accepted || !wait_status(c, 2s, holding)) return false;
        const CommandReply r = c.send_program(program);
        if (!r.accepted)
          std::fprintf(stderr, "program refused: %s\n", std::string(r.message()).c_str());
        return r.accepted && c.start_program().accepted;
      },
      [](CoreClient& c) { c.heartbeat(); });
  ASSERT_TRUE(runner.script_ok());
  // Cruising in the first segment (0.21 m long, 1.5 s, peak 0.21 m/s), far enough from the
  // second that the stop (console timeout + feed ramp) ends on the first.
  ASSERT_TRUE(wait_status(watcher, 3s,
                          [](const StatusSnapshot& s) {
                            return s.program == ProgramState::running && s.program_segment == 0 &&
                                   speed(s) > 0.15;
                          }))
      << "never cruising in the first segment: " << program_state_name(watcher.status().program);
  watcher.skip_telemetry();
  const std::int64_t killed = runner.kill();
  const StopTimes t = measure_stop(watcher, killed, CoreState::moving, CoreState::fault);
  std::cout << "[measured] console killed while a program ran: stop began after " << t.to_stop * 1e3
            << " ms, at rest (drives off) after " << t.to_rest * 1e3 << " ms\n";
  EXPECT_GT(t.to_stop, 0.15);
  EXPECT_LT(t.to_rest, 0.6);  // timeout 200 ms + feed ramp 100 ms + settling
  const StatusSnapshot st = watcher.status();
  EXPECT_EQ(st.state, CoreState::fault);
  EXPECT_EQ(st.fault, FaultCode::console_lost) << st.fault_message();
  EXPECT_FALSE(st.drives_enabled);
  EXPECT_EQ(st.program, ProgramState::ready) << "the program stays loaded, not running";
  // Stopped along the path: the rest pose lies on the first segment's line.
  const Eigen::Vector2d a = kStart.head<2>(), b = mid.head<2>();
  const Eigen::Vector2d p(t.rest.measured[0], t.rest.measured[1]);
  const Eigen::Vector2d u = (b - a).normalized();
  const double off_path = std::abs(u.x() * (p - a).y() - u.y() * (p - a).x());
  std::cout << "[measured] rest pose " << off_path * 1e3 << " mm off the programmed line\n";
  EXPECT_LT(off_path, 0.0025);
}

// ------------------------------------------------------------- core stall ---

TEST(FaultMatrix, CoreFrozenBySigstopIsSeenLostThenResumesHolding) {
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm, {"--config", default_config()});
  CoreClient client = connect_when_up(shm);
  ASSERT_TRUE(client.enable().accepted);
  ASSERT_TRUE(wait_status(client, 2s, holding)) << "not holding after enable";
  const StatusSnapshot before = client.status();
  ASSERT_TRUE(client.core_alive());
  core_process->kill(SIGSTOP);
  const std::int64_t stopped = monotonic_ns();
  while (client.core_alive() && seconds_between(stopped, monotonic_ns()) < 2.0) {
    client.heartbeat();
    std::this_thread::sleep_for(1ms);
  }
  const double seen_lost = seconds_between(stopped, monotonic_ns());
  EXPECT_FALSE(client.core_alive());
  // A command to a frozen core is an error, not a hang.
  const std::int64_t send_at = monotonic_ns();
  EXPECT_THROW(client.ping(), ProtocolError);
  const double send_failed = seconds_between(send_at, monotonic_ns());
  idle(client, 500ms);  // the stimulus: frozen for half a second
  core_process->kill(SIGCONT);
  const std::int64_t resumed = monotonic_ns();
  while (!client.core_alive() && seconds_between(resumed, monotonic_ns()) < 2.0) {
    client.heartbeat();
    std::this_thread::sleep_for(1ms);
  }
  const double seen_alive = seconds_between(resumed, monotonic_ns());
  std::cout << "[measured] core SIGSTOPped: client saw it lost after " << seen_lost * 1e3
            << " ms (a command failed after " << send_failed * 1e3
            << " ms); after SIGCONT alive again after " << seen_alive * 1e3 << " ms\n";
  EXPECT_LT(seen_lost, 0.2);
  EXPECT_TRUE(client.core_alive());
  // The loop has caught up and published its status since (the frozen period counted). The
  // simulated plant waited with it, so nothing latches (stop_test.cpp asks for the stall
  // supervision and sees it latch).
  EXPECT_TRUE(wait_status(client, 2s, [&](const StatusSnapshot& s) {
    return s.loop.overruns > before.loop.overruns && s.state != CoreState::disabled;
  })) << "no status with the frozen period after SIGCONT";
  const CommandReply ping = client.ping();
  EXPECT_TRUE(ping.accepted) << ping.message();
  const StatusSnapshot after = client.status();
  std::cout << "[measured] after SIGCONT: state " << state_name(after.state) << ", fault "
            << fault_name(after.fault) << ", overruns " << before.loop.overruns << " -> "
            << after.loop.overruns << ", setpoint moved "
            << std::hypot(after.setpoint[0] - before.setpoint[0],
                          after.setpoint[1] - before.setpoint[1]) *
                   1e3
            << " mm\n";
  EXPECT_EQ(after.state, CoreState::enabled) << after.fault_message();
  EXPECT_EQ(after.fault, FaultCode::none) << after.fault_message();
  EXPECT_TRUE(after.drives_enabled);
  EXPECT_EQ(after.setpoint, before.setpoint);
  EXPECT_LT(std::hypot(after.pose[0] - before.pose[0], after.pose[1] - before.pose[1]), 1e-5);
  EXPECT_GT(after.loop.overruns, before.loop.overruns) << "the frozen period is counted as overrun";
}

// ------------------------------------------------------- telemetry overrun ---

TEST(FaultMatrix, TelemetryUnreadForFiveSecondsCountsEveryDroppedSample) {
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm, {"--config", default_config()});
  CoreClient client = connect_when_up(shm);
  ASSERT_TRUE(client.enable().accepted);
  std::vector<TelemetrySample> batch(kTelemetryRingSize);
  client.skip_telemetry();
  TelemetryRead r;
  ASSERT_TRUE(test::wait_until(2s, [&] { return (r = client.read_telemetry(batch)).count > 0; }))
      << "no telemetry within 2 s";
  const std::uint64_t first = batch[0].tick;
  std::uint64_t delivered = r.count, dropped = r.dropped, last = batch[r.count - 1].tick;
  const std::uint64_t commands_before = client.status().commands_accepted;
  // Stop reading (heartbeat only) for 5.5 s: the 8192-sample ring holds 4.1 s.
  const auto until = std::chrono::steady_clock::now() + 5500ms;
  while (std::chrono::steady_clock::now() < until) {
    client.heartbeat();
    std::this_thread::sleep_for(20ms);
  }
  std::size_t gaps_after = 0;
  for (int i = 0; i < 5; ++i) {
    r = client.read_telemetry(batch);
    for (std::size_t k = 0; k < r.count; ++k) {
      if (batch[k].tick != last + 1 && !(k == 0 && r.dropped > 0)) ++gaps_after;
      if (k == 0 && r.dropped > 0) {
        EXPECT_EQ(batch[0].tick, last + 1 + r.dropped);
      }
      last = batch[k].tick;
    }
    delivered += r.count;
    dropped += r.dropped;
    std::this_thread::sleep_for(10ms);
  }
  const std::uint64_t produced = last - first + 1;
  std::cout << "[measured] telemetry unread 5.5 s: produced " << produced << ", delivered "
            << delivered << ", dropped " << dropped << " (client total "
            << client.telemetry_dropped_total() << ")\n";
  // 5.5 s at 2 kHz is 11,000 samples, 2,800 more than the ring holds; a loaded machine's loop
  // (the ASan build beside other work) produced 10,000. Drops there must be, and each counted.
  EXPECT_GT(dropped, 1000u);
  EXPECT_EQ(dropped, produced - delivered);
  EXPECT_EQ(client.telemetry_dropped_total(), dropped);
  EXPECT_EQ(gaps_after, 0u);
  const CommandReply ping = client.ping();
  EXPECT_TRUE(ping.accepted) << ping.message();
  // The status snapshot is republished every 10 ms: wait for it to show the ping.
  wait_status(client, 2s,
              [&](const StatusSnapshot& s) { return s.commands_accepted >= commands_before + 1; });
  const StatusSnapshot st = client.status();
  EXPECT_EQ(st.state, CoreState::enabled);
  EXPECT_EQ(st.fault, FaultCode::none);
  EXPECT_EQ(st.commands_accepted, commands_before + 1);
  EXPECT_TRUE(client.core_alive());
}

// ----------------------------------------------------------- drive forces ---

TEST(FaultMatrix, SixtyNewtonDrivesRefuseAFastMoveAndNeverExceedTheirLimit) {
  const test::TempConfig weak("[drives]\nforce_limit_N = 60.0\n");
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm, {"--config", weak.path()});
  CoreClient client = connect_when_up(shm);
  ASSERT_TRUE(client.enable().accepted);
  ASSERT_TRUE(wait_status(client, 2s, holding)) << "not holding after enable";
  const CommandReply fast = client.move_to(kEnd, 0.4, Profile::sine_ramp);
  EXPECT_FALSE(fast.accepted);
  EXPECT_EQ(fast.reason, RejectReason::drive_force) << fast.message();
  std::cout << "[measured] 60 N drives, paper move in 0.4 s: " << reject_reason_name(fast.reason)
            << ": " << fast.message() << "\n";
  // The shortest whole-second duration the plan check accepts, then run it.
  double accepted_s = 0.0;
  client.skip_telemetry();
  for (double d = 1.0; d <= 6.0 && accepted_s == 0.0; d += 1.0) {
    const CommandReply r = client.move_to(kEnd, d, Profile::sine_ramp);
    if (r.accepted) {
      accepted_s = d;
    } else {
      EXPECT_EQ(r.reason, RejectReason::drive_force) << r.message();
    }
  }
  ASSERT_GT(accepted_s, 0.0);
  int settled = 0;
  auto samples = collect(
      client, std::chrono::milliseconds(static_cast<int>(accepted_s * 1000) + 2000),
      [&](const TelemetrySample& s) { return s.state == CoreState::enabled && ++settled > 200; });
  // Then jog at full speed, reversing, to ask for as much force as a jog can.
  const Vec3 jog_max = client.status().jog_max_velocity;
  for (int i = 0; i < 8; ++i) {
    const double v = (i % 2 ? -1.0 : 1.0) * jog_max[0];
    for (int k = 0; k < 10; ++k) {
      client.jog(PoseRate(v, 0, 0), 0.15);
      const auto more = collect(client, 20ms);
      samples.insert(samples.end(), more.begin(), more.end());
    }
  }
  double peak = 0.0;
  std::size_t saturated = 0;
  for (const auto& s : samples) {
    for (double f : s.drive_force) peak = std::max(peak, std::abs(f));
    if (s.flags & kSaturated) ++saturated;
  }
  const StatusSnapshot st = client.status();
  std::cout << "[measured] 60 N drives: move accepted at " << accepted_s << " s, peak drive force "
            << peak << " N over " << samples.size() << " samples, " << saturated
            << " saturated ticks; final state " << state_name(st.state) << "\n";
  EXPECT_LE(peak, 60.0 + 1e-9);
  EXPECT_NE(st.state, CoreState::fault) << st.fault_message();
}

// -------------------------------------------------------- workspace limits ---

TEST(FaultMatrix, JogTowardEachLimitStopsShortWithoutAFault) {
  const Machine machine = default_machine();
  struct Direction {
    const char* limit;
    PoseRate unit;
  } directions[] = {
      {"arms flat (+y)", PoseRate(0, 1, 0)},
      {"arms steep (-y)", PoseRate(0, -1, 0)},
      {"strokes (+x)", PoseRate(1, 0, 0)},
      {"strokes (-x)", PoseRate(-1, 0, 0)},
  };
  for (const Direction& d : directions) {
    const std::string shm = unique_shm_name();
    auto core_process =
        start_core(shm, {"--config", default_config(), "--start-pose", "1.15,-0.5,0"});
    CoreClient client = connect_when_up(shm);
    ASSERT_TRUE(client.enable().accepted);
    const Vec3 jog_max = client.status().jog_max_velocity;
    const PoseRate v(d.unit.x() * jog_max[0], d.unit.y() * jog_max[1], 0.0);
    client.skip_telemetry();
    bool boundary = false;
    std::int64_t boundary_ns = 0;
    std::vector<TelemetrySample> batch(kTelemetryRingSize);
    const auto until = std::chrono::steady_clock::now() + 10s;
    while (!boundary && std::chrono::steady_clock::now() < until) {
      const CommandReply r = client.jog(v, 0.15);
      ASSERT_TRUE(r.accepted) << d.limit << ": " << r.message();
      const TelemetryRead t = client.read_telemetry(batch);
      for (std::size_t i = 0; i < t.count && !boundary; ++i)
        if (batch[i].flags & kJogAtBoundary) {
          boundary = true;
          boundary_ns = batch[i].time_ns;
        }
      std::this_thread::sleep_for(20ms);
    }
    ASSERT_TRUE(boundary) << d.limit;
    const auto rest = collect(client, 1500ms);
    ASSERT_FALSE(rest.empty());
    double peak = 0.0;
    for (const auto& s : rest)
      for (double f : s.drive_force) peak = std::max(peak, std::abs(f));
    const StatusSnapshot st = client.status();
    const Pose held = from_wire(st.setpoint);
    // How far the boundary is: step along the jog direction until the check fails.
    double margin = 0.0;
    while (
        margin < 0.1 &&
        check_workspace(machine, held + Pose(d.unit.x() * margin, d.unit.y() * margin, 0.0)).ok())
      margin += 1e-4;
    const auto rest_sample = first_rest(rest, boundary_ns, CoreState::enabled);
    std::cout << "[measured] jog toward " << d.limit << ": held " << margin * 1e3
              << " mm short of the boundary, at rest "
              << (rest_sample ? seconds_between(boundary_ns, rest_sample->time_ns) * 1e3 : -1.0)
              << " ms after the boundary flag; state " << state_name(st.state) << "\n";
    EXPECT_EQ(st.state, CoreState::enabled) << d.limit << ": " << st.fault_message();
    EXPECT_EQ(st.fault, FaultCode::none) << d.limit;
    EXPECT_TRUE(check_workspace(machine, held).ok()) << d.limit;
    EXPECT_TRUE(check_workspace(machine, from_wire(st.pose)).ok()) << d.limit;
    EXPECT_LT(margin, 0.03) << d.limit << ": it should get close to the limit";
    EXPECT_LE(peak, machine.limits.drive_force);
  }
}

TEST(FaultMatrix, MoveBeyondEachLimitIsRefusedWithTheReasonAndNothingMoves) {
  const std::string shm = unique_shm_name();
  auto core_process =
      start_core(shm, {"--config", default_config(), "--start-pose", "1.15,-0.5,0"});
  CoreClient client = connect_when_up(shm);
  ASSERT_TRUE(client.enable().accepted);
  ASSERT_TRUE(wait_status(client, 2s, holding)) << "not holding after enable";
  const Vec3 hold = client.status().setpoint;
  struct Case {
    const char* limit;
    Pose target;
    const char* says;
  } cases[] = {
      {"arms flat", Pose(1.15, -0.05, 0.0), "flat"},
      {"arms steep", Pose(1.15, -0.86, 0.0), "steep"},
      {"stroke", Pose(2.4, -0.5, 0.0), ""},
      {"arms' reach", Pose(1.15, -0.95, 0.0), ""},
  };
  for (const Case& c : cases) {
    const CommandReply r = client.move_to(c.target, 2.0);
    std::cout << "[measured] move toward " << c.limit << ": "
              << (r.accepted ? "accepted" : "refused") << ", " << reject_reason_name(r.reason)
              << ": " << r.message() << "\n";
    EXPECT_FALSE(r.accepted) << c.limit;
    EXPECT_EQ(r.reason, RejectReason::workspace) << c.limit << ": " << r.message();
    EXPECT_NE(r.message().find(c.says), std::string_view::npos) << r.message();
    // Whatever the refused move did would show in the next status publications.
    ASSERT_TRUE(status_republished(client, client.status().tick)) << "no status published";
    const StatusSnapshot st = client.status();
    EXPECT_EQ(st.state, CoreState::enabled);
    EXPECT_EQ(st.setpoint, hold) << c.limit;
  }
}

// ------------------------------------------------------ e-stop, every state ---

struct EstopCase {
  const char* state;
  std::function<bool(CoreClient&)> prepare;  ///< brings the core into the state
};

/// Reset, enable, and move back to the start pose if the last stop left it elsewhere.
bool enabled_at_start(CoreClient& c) {
  if (c.status().state == CoreState::fault && !c.reset().accepted) return false;
  if (!c.enable().accepted || !wait_status(c, 2s, holding)) return false;
  const Vec3 at = c.status().setpoint;
  if (std::hypot(at[0] - kStart.x(), at[1] - kStart.y()) > 1e-3 ||
      std::abs(at[2] - kStart.z()) > 1e-3) {
    const CommandReply back = c.move_to(kStart, 1.5);
    if (!back.accepted) {
      std::cerr << "move back to the start refused: " << back.message() << "\n";
      return false;
    }
    // The status is published every 10 ms: wait for the arrival at rest, not just for "enabled".
    const auto arrived = [](const StatusSnapshot& s) {
      return holding(s) &&
             std::hypot(s.setpoint[0] - kStart.x(), s.setpoint[1] - kStart.y()) < 1e-6;
    };
    if (!wait_status(c, 3s, arrived)) return false;
  }
  const StatusSnapshot st = c.status();
  if (st.state != CoreState::enabled)
    std::cerr << "not enabled at the start: " << st.fault_message() << "\n";
  return st.state == CoreState::enabled;
}

bool program_running(CoreClient& c) {
  if (!enabled_at_start(c)) return false;
  const std::vector<Segment> program{line_segment(kStart, kEnd, 3.0)};
  if (!c.send_program(program).accepted || !c.start_program().accepted) return false;
  // Under way (the 3 s line peaks at 0.21 m/s).
  return wait_status(c, 3s, [](const StatusSnapshot& s) {
    return s.program == ProgramState::running && speed(s) > 0.1;
  });
}

TEST(FaultMatrix, EstopInEveryStateEndsInFaultAtRestWithDrivesOff) {
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm, {"--config", default_config()});
  CoreClient client = connect_when_up(shm);
  const EstopCase cases[] = {
      {"disabled", [](CoreClient& c) { return c.status().state == CoreState::disabled; }},
      {"enabled", enabled_at_start},
      {"jogging",
       [](CoreClient& c) {
         if (!enabled_at_start(c)) return false;
         // Renewing the jog every 20 ms until it runs at its 0.2 m/s (at most 2 s).
         for (int i = 0; i < 100; ++i) {
           if (!c.jog(PoseRate(0.2, 0, 0), 0.15).accepted) return false;
           const StatusSnapshot s = c.status();
           if (s.state == CoreState::jogging && s.velocity[0] > 0.19) return true;
           idle(c, 20ms);
         }
         return false;
       }},
      {"moving",
       [](CoreClient& c) {
         if (!enabled_at_start(c) || !c.move_to(kEnd, 2.0).accepted) return false;
         // Under way (the 2 s move peaks at 0.32 m/s).
         return wait_status(c, 3s, [](const StatusSnapshot& s) {
           return s.state == CoreState::moving && speed(s) > 0.2;
         });
       }},
      {"program running", program_running},
      {"program paused",
       [](CoreClient& c) {
         if (!program_running(c) || !c.pause_program().accepted) return false;
         return wait_status(c, 2s, [](const StatusSnapshot& s) {
           return s.program == ProgramState::paused && speed(s) < 0.005;
         });
       }},
      {"fault (e-stop latched)",
       [](CoreClient& c) {
         if (!enabled_at_start(c)) return false;
         c.estop();
         return wait_status(c, 2s,
                            [](const StatusSnapshot& s) { return s.state == CoreState::fault; });
       }},
  };
  for (const EstopCase& e : cases) {
    if (client.status().state == CoreState::fault) {
      ASSERT_TRUE(wait_status(client, 2s,
                              [](const StatusSnapshot& s) { return s.state == CoreState::fault; }));
      const CommandReply r = client.reset();
      ASSERT_TRUE(r.accepted) << e.state << ": " << r.message();
    }
    ASSERT_TRUE(e.prepare(client))
        << e.state << ": could not reach the state (" << state_name(client.status().state) << ", "
        << client.status().fault_message() << ")";
    const CoreState was = client.status().state;
    client.skip_telemetry();
    const std::int64_t pressed = monotonic_ns();
    const CommandReply r = client.estop();
    EXPECT_TRUE(r.accepted) << e.state << ": " << r.message();
    int rest_samples = 0;
    const auto samples = collect(client, 3000ms, [&](const TelemetrySample& s) {
      return s.state == CoreState::fault && (s.flags & kDrivesEnabled) == 0 && speed(s) < 0.005 &&
             ++rest_samples > 20;
    });
    std::optional<TelemetrySample> off;
    double peak = 0.0;
    for (const auto& s : samples) {
      for (double f : s.drive_force) peak = std::max(peak, std::abs(f));
      if (!off && s.state == CoreState::fault && (s.flags & kDrivesEnabled) == 0 &&
          speed(s) < 0.005)
        off = s;
    }
    ASSERT_TRUE(off) << e.state;
    const StatusSnapshot st = client.status();
    std::cout << "[measured] e-stop while " << e.state << " (" << state_name(was)
              << "): " << state_name(st.state) << ", fault " << fault_name(st.fault)
              << ", drives off and at rest after " << seconds_between(pressed, off->time_ns) * 1e3
              << " ms, peak force " << peak << " N\n";
    EXPECT_EQ(st.state, CoreState::fault) << e.state;
    EXPECT_EQ(st.fault, FaultCode::estop) << e.state;
    EXPECT_FALSE(st.drives_enabled) << e.state;
    EXPECT_NE(st.program, ProgramState::running) << e.state;
    EXPECT_LT(seconds_between(pressed, off->time_ns), 1.2) << e.state << ": stop timeout is 1 s";
    EXPECT_LE(peak, 750.0);
  }
}

}  // namespace
}  // namespace archi
