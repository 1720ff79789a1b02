// Programs longer than the core's queue through a real archi-rtcore (--plant sim):
// - archi-ctl run of a CAM-like circle of 0.05 mm chords, about 10⁵ segments, streamed while it
//   runs; measured on the telemetry of a second client: the setpoint's distance from the
//   circle (the chords are 6 nm from it), the feed, the drive forces, no sample lost;
// - a client that feeds too slowly for the program: it holds, without a fault and without a
//   step in the setpoint's velocity (bounded by the program's own, sampled independently),
//   and runs to its end; the core counts the holds.
// Prints what it measured ("[measured] ...").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <future>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/protocol/program_feed.hpp"
#include "archi/trajectory/sample.hpp"
#include "contour_program.hpp"
#include "process_harness.hpp"
#include "velocity_step.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;

const Eigen::Vector2d kCentre(1.150, -0.550);  // test::contour's
constexpr double kRadius = 0.050;

/// `turns` of the circle in chords of `chord_mm`.
std::vector<Eigen::Vector2d> circle_turns(double chord_mm, int turns) {
  const auto turn = test::contour(kRadius * 1e3, chord_mm, false);
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k < turns; ++k) points.insert(points.end(), turn.begin(), turn.end() - 1);
  points.push_back(turn.back());
  return points;
}

// That archi-ctl keeps the queue full is a claim about an optimised client: a sanitized one
// on a loaded machine may fall behind, and then the program holds (the other test's case);
// what is checked under a sanitizer is the rest: memory, the path, no fault.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kClientKeepsPace = false;
#else
constexpr bool kClientKeepsPace = true;
#endif

TEST(StreamedRun, ArchiCtlRunsA100kSegmentContourAtItsFeedWithinTheTolerance) {
  const std::string shm = test::unique_shm_name();
  auto core = test::start_core(shm);
  CoreClient watcher = test::connect_when_up(shm);
  ASSERT_EQ(test::ctl(shm, {"enable"}).first, 0);
  const double feed = 12000.0 / 60000.0, tolerance = 0.02e-3;
  const test::TempFile program(test::program_of(circle_turns(0.05, 16), 12000.0, "G64 P0.02"),
                               ".ngc");
  watcher.skip_telemetry();
  test::Process run(test::binary("archi-ctl"), {"--shm-name", shm, "run", program.path()});

  // Every sample of the run, judged as it comes: on the circle once the setpoint reached it.
  std::vector<TelemetrySample> batch(kTelemetryRingSize);
  double deviation = 0.0, least_feed = 1.0, peak_force = 0.0, on_circle_s = 0.0;
  std::uint64_t samples = 0, dropped = 0;
  bool reached = false, ended = false;
  const auto limit = std::chrono::steady_clock::now() + 150s;
  while (!ended && std::chrono::steady_clock::now() < limit) {
    watcher.heartbeat();
    const TelemetryRead r = watcher.read_telemetry(batch);
    dropped += r.dropped;
    for (std::size_t i = 0; i < r.count; ++i) {
      const TelemetrySample& s = batch[i];
      ++samples;
      const Eigen::Vector2d p(s.desired[0], s.desired[1]);
      const double off = std::abs((p - kCentre).norm() - kRadius);
      reached = reached || (s.state == CoreState::moving && off < 1e-9);
      if (reached && s.state == CoreState::moving) {
        deviation = std::max(deviation, off);
        on_circle_s += 0.0005;
        // The feed past the first and before the last 0.1 s (the ramps at the program's ends).
        if (on_circle_s > 0.1 && std::hypot(s.desired_velocity[0], s.desired_velocity[1]) > 0.0)
          least_feed = std::min(least_feed, s.feed);
        for (const double f : s.drive_force) peak_force = std::max(peak_force, std::abs(f));
      }
      ended = ended || (reached && s.state == CoreState::enabled);
    }
    std::this_thread::sleep_for(5ms);
  }
  const std::optional<int> rc = run.wait(30s);
  ASSERT_TRUE(ended) << "the program did not end within 150 s\n" << run.output();
  EXPECT_EQ(rc.value_or(-1), 0) << run.output();
  const std::string out = run.output();
  EXPECT_NE(out.find("streamed in"), std::string::npos) << out;
  if (kClientKeepsPace) {
    EXPECT_NE(out.find("held 0 times"), std::string::npos) << out;
  }
  const std::size_t at = out.find("running ");
  const std::size_t n =
      at == std::string::npos ? 0 : std::stoul(out.substr(out.find(": ", at) + 2));
  EXPECT_GE(n, 100'000u) << out;
  const StatusSnapshot st = watcher.status();
  EXPECT_EQ(st.fault, FaultCode::none) << st.fault_message();
  EXPECT_EQ(dropped, 0u) << "the watcher kept up";
  EXPECT_LE(deviation, tolerance);
  if (kClientKeepsPace) {
    EXPECT_EQ(st.program_starved, 0u);
    EXPECT_GT(least_feed, 0.99) << "no slowdown inside the smooth contour";
  }
  std::cout << "[measured] " << n << " segments streamed through the core, " << on_circle_s
            << " s on the circle at " << feed * 60000.0 << " mm/min: largest deviation "
            << deviation * 1e3 << " mm (P " << tolerance * 1e3 << " mm), least feed "
            << 100.0 * least_feed << " %, peak drive force " << peak_force << " N, " << samples
            << " samples, none lost\n";
}

// The time-optimal feed planned in windows from the file (fastest_in_windows.hpp): a program
// longer than the core's queue streamed at it, to its end on the circle, without a fault. It
// may hold: the windows plan fewer segments a second than 0.05 mm chords at 12 m/min ask.
TEST(StreamedRun, ArchiCtlStreamsALongProgramAtTheTimeOptimalFeed) {
  const std::string shm = test::unique_shm_name();
  auto core = test::start_core(shm);
  CoreClient watcher = test::connect_when_up(shm);
  ASSERT_EQ(test::ctl(shm, {"enable"}).first, 0);
  const test::TempFile program(test::program_of(circle_turns(0.05, 2), 12000.0, "G64 P0.02"),
                               ".ngc");
  test::Process run(test::binary("archi-ctl"),
                    {"--shm-name", shm, "run", program.path(), "--feed", "time-optimal"});
  const std::optional<int> rc = run.wait(120s);
  const std::string out = run.output();
  EXPECT_EQ(rc.value_or(-1), 0) << out;
  EXPECT_NE(out.find("of the time-optimal feed"), std::string::npos) << out;
  EXPECT_NE(out.find("streamed in"), std::string::npos) << out;
  const std::size_t at = out.find("running ");
  const std::size_t n =
      at == std::string::npos ? 0 : std::stoul(out.substr(out.find(": ", at) + 2));
  EXPECT_GT(n, kProgramCapacity) << out;
  const StatusSnapshot st = watcher.status();
  EXPECT_EQ(st.fault, FaultCode::none) << st.fault_message();
  EXPECT_LT(std::abs((from_wire(st.setpoint).head<2>() - kCentre).norm() - kRadius), 1e-6)
      << "it ends on the circle";
  std::cout << "[measured] " << out;
}

TEST(StreamedRun, AClientTooSlowForTheProgramMakesItHoldNeverFault) {
  const MachineConfig config = load_machine_config(ARCHI_SOURCE_DIR "/resources/archi.toml");
  const std::string shm = test::unique_shm_name();
  auto core = test::start_core(shm);
  CoreClient client = test::connect_when_up(shm);
  ASSERT_TRUE(client.enable().accepted);
  ASSERT_TRUE(test::wait_status(client, 2s, test::holding));
  ProgramPlanning planning;
  planning.path = config.path;
  const PlannedProgram planned =
      plan_program(parse_program(test::program_of(circle_turns(0.05, 2), 12000.0, "G64 P0.02")),
                   from_wire(client.status().setpoint), planning);
  ASSERT_TRUE(planned.ok()) << planned.error().message;
  const std::vector<Segment>& segments = planned->segments;
  ASSERT_GT(segments.size(), kProgramCapacity + 2048);

  // Batches of 256 every 250 ms: 1,024 segments a second where the program runs 4,000.
  ProgramFeed feed(segments, 256);
  const CommandReply loaded = feed.load(client);
  ASSERT_TRUE(loaded.accepted) << loaded.message();
  client.skip_telemetry();
  ASSERT_TRUE(client.start_program().accepted);
  std::vector<TelemetrySample> batch(kTelemetryRingSize);
  double largest_step = 0.0;
  PoseRate before = PoseRate::Zero();
  bool moved = false, ended = false;
  // The override stays at 100 % and nothing pauses: each time the feed starts to fall, the
  // queue ran dry (the core counts these, also one the next batch ends before rest); each
  // time it reaches 0, the program holds.
  int ramps_seen = 0, holds_seen = 0;
  bool falling = false, held = false;
  double feed_before = 1.0;
  auto next_top_up = std::chrono::steady_clock::now();
  const auto limit = std::chrono::steady_clock::now() + 60s;
  while (!ended && std::chrono::steady_clock::now() < limit) {
    client.heartbeat();
    if (std::chrono::steady_clock::now() >= next_top_up) {
      const auto r = feed.top_up(client, client.status());
      if (r) {
        ASSERT_TRUE(r->accepted) << r->message();
      }
      next_top_up += 250ms;
    }
    const TelemetryRead r = client.read_telemetry(batch);
    for (std::size_t i = 0; i < r.count; ++i) {
      const TelemetrySample& s = batch[i];
      ASSERT_NE(s.state, CoreState::fault);
      const PoseRate v = from_wire(s.desired_velocity);
      if (moved) largest_step = std::max(largest_step, (v - before).head<2>().norm());
      before = v;
      moved = moved || s.state == CoreState::moving;
      const bool now_falling = s.state == CoreState::moving && s.feed < feed_before;
      if (now_falling && !falling) ++ramps_seen;
      falling = now_falling;
      feed_before = s.feed;
      const bool holding = s.state == CoreState::moving && s.feed == 0.0;
      if (holding && !held) ++holds_seen;
      held = holding;
      ended = ended || (moved && s.state == CoreState::enabled);
    }
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_TRUE(ended) << "the program did not end within 60 s";
  const StatusSnapshot s = client.status();
  EXPECT_EQ(s.fault, FaultCode::none) << s.fault_message();
  EXPECT_TRUE(feed.complete());
  EXPECT_GE(holds_seen, 2) << "the slow client made the program hold";
  EXPECT_EQ(static_cast<int>(s.program_starved), ramps_seen)
      << "the counter counts each time the queue ran dry";
  const Segment& last = segments.back();
  EXPECT_LT((from_wire(s.setpoint) - sample(last, last.duration).pose).head<2>().norm(), 1e-9);
  const double bound = test::velocity_step_bound(segments, 0.0005, config.control.feed_ramp_rate());
  EXPECT_LT(largest_step, bound) << "each hold ramps the feed, never cuts it";
  std::cout << "[measured] a client feeding 1,024 segments/s to a program running 4,000: "
            << s.program_starved << " times dry, " << holds_seen
            << " of them to a hold, largest velocity step " << largest_step * 1e3
            << " mm/s a tick (bound " << bound * 1e3 << "), no fault, at its end\n";
}

}  // namespace
}  // namespace archi
