// A dense CAM-like contour through a real archi-rtcore (--plant sim), measured on its
// telemetry: the setpoint's distance from the programmed polyline (brute force over every
// chord), the feed achieved, no stop inside the contour, the drive forces and speeds within
// their limits, and the nacelle's own tracking. Prints what it measured ("[measured] ...").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/program/plan_program.hpp"
#include "contour_program.hpp"
#include "process_harness.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;

std::string default_config() { return ARCHI_SOURCE_DIR "/resources/archi.toml"; }

TEST(ContinuousPathRun, DenseCircleThroughTheCoreStaysWithinTheToleranceAtTheFeed) {
  const MachineConfig config = load_machine_config(default_config());
  const auto points = test::contour(50.0, 0.1, false);
  const double feed_mm_per_min = 12000.0, tolerance_mm = 0.02;
  const double feed = feed_mm_per_min / 60000.0;
  const std::string shm = test::unique_shm_name();
  auto core = test::start_core(shm, {"--config", default_config()});
  CoreClient client = test::connect_when_up(shm);
  ASSERT_TRUE(client.enable().accepted);
  ASSERT_TRUE(test::wait_status(client, 2s, test::holding));
  const Pose start = from_wire(client.status().setpoint);
  ProgramPlanning planning;
  planning.path = config.path;
  const PlannedProgram planned = plan_program(
      parse_program(test::program_of(points, feed_mm_per_min, "G64 P0.02")), start, planning);
  ASSERT_TRUE(planned.ok()) << planned.error().message;
  const CommandReply loaded = client.send_program(planned->segments);
  ASSERT_TRUE(loaded.accepted) << loaded.message();
  client.skip_telemetry();
  ASSERT_TRUE(client.start_program().accepted);
  bool moved = false;
  const auto samples = test::collect(client, 30s, [&](const TelemetrySample& s) {
    moved = moved || s.state == CoreState::moving;
    return moved && s.state == CoreState::enabled;
  });
  ASSERT_TRUE(moved);
  ASSERT_EQ(samples.back().state, CoreState::enabled) << "the program ran to its end";
  EXPECT_EQ(client.status().fault, FaultCode::none) << client.status().fault_message();

  // The contour part: from the first sample on the contour's first point to the end.
  const Eigen::Vector2d first = points.front();
  auto on_contour = std::find_if(samples.begin(), samples.end(), [&](const TelemetrySample& s) {
    return s.state == CoreState::moving &&
           (Eigen::Vector2d(s.desired[0], s.desired[1]) - first).norm() < 1e-7;
  });
  ASSERT_NE(on_contour, samples.end());
  double deviation = 0.0, tracking = 0.0, peak_force = 0.0, slowest = 1e9, distance = 0.0;
  int inside = 0, saturated = 0;
  const std::size_t count = static_cast<std::size_t>(samples.end() - on_contour);
  // The ramps at both ends: up to the feed at the path acceleration, and the smoothing.
  const double ramp = feed / config.path.acceleration + 2.0 * config.path.smoothing_time;
  const double from = on_contour->time + ramp, to = samples.back().time - ramp;
  for (std::size_t k = 0; k < count; ++k) {
    const TelemetrySample& s = *(on_contour + static_cast<std::ptrdiff_t>(k));
    const Eigen::Vector2d desired(s.desired[0], s.desired[1]);
    deviation = std::max(deviation, test::distance_to_polyline(desired, points));
    tracking = std::max(tracking, std::hypot(s.error[0], s.error[1]));
    for (double f : s.drive_force) peak_force = std::max(peak_force, std::abs(f));
    if ((s.flags & kSaturated) != 0) ++saturated;
    if (s.time > from && s.time < to) {  // the middle, past the ramps
      const double v = std::hypot(s.desired_velocity[0], s.desired_velocity[1]);
      slowest = std::min(slowest, v);
      distance += v;
      ++inside;
    }
  }
  const double mean = distance / inside;
  std::cout << "[measured] circle R50 mm of " << points.size() - 1 << " chords of 0.1 mm, F"
            << feed_mm_per_min << " G64 P" << tolerance_mm << ", " << planned->segments.size()
            << " segments through the core: setpoint within " << deviation * 1e3
            << " mm of the polyline, tracking error up to " << tracking * 1e3 << " mm, feed "
            << mean / feed * 100.0 << " % of F on average and " << slowest / feed * 100.0
            << " % at its lowest, peak drive force " << peak_force << " N (limit "
            << config.machine.limits.drive_force << " N), " << saturated << " saturated ticks\n";
  EXPECT_LE(deviation, tolerance_mm * 1e-3 + 1e-9);
  EXPECT_GE(mean, 0.90 * feed);
  EXPECT_GE(slowest, 0.90 * feed) << "no stop and no slowdown inside a smooth contour";
  EXPECT_LE(peak_force, config.machine.limits.drive_force);
  EXPECT_EQ(saturated, 0);
}

// The core's own check, not the planner's: a blended chain whose velocity steps at one join
// (the entry rate of a middle segment raised by half, its geometry unchanged) sent raw to a
// real core is refused naming that join, and nothing moves.
TEST(ContinuousPathRun, ACoreRefusesAChainWhoseVelocityStepsAtAJoin) {
  const MachineConfig config = load_machine_config(default_config());
  const auto points = test::contour(50.0, 0.1, false);
  const std::string shm = test::unique_shm_name();
  auto core = test::start_core(shm, {"--config", default_config()});
  CoreClient client = test::connect_when_up(shm);
  ASSERT_TRUE(client.enable().accepted);
  ASSERT_TRUE(test::wait_status(client, 2s, test::holding));
  const StatusSnapshot before = client.status();
  ProgramPlanning planning;
  planning.path = config.path;
  PlannedProgram planned =
      plan_program(parse_program(test::program_of(points, 6000.0, "G64 P0.02")),
                   from_wire(before.setpoint), planning);
  ASSERT_TRUE(planned.ok()) << planned.error().message;
  std::vector<Segment> chain = planned->segments;
  ASSERT_GT(chain.size(), 10u);
  const std::size_t stepped = chain.size() / 2;
  chain[stepped].law.rate_in *= 1.5;
  const CommandReply loaded = client.send_program(chain);
  EXPECT_FALSE(loaded.accepted) << "a chain with a velocity step was accepted";
  const std::string why(loaded.message());
  // The reply holds the plan check's reason whole: the join, both speeds and the rule.
  EXPECT_EQ(why.rfind("segment " + std::to_string(stepped + 1) + ", ", 0), 0u) << why;
  EXPECT_NE(why.find("where segment " + std::to_string(stepped) + " ends at"), std::string::npos)
      << why;
  EXPECT_NE(why.find("a continuous path keeps its velocity at every join"), std::string::npos)
      << why;
  std::cout << "[measured] core's refusal: " << why << "\n";
  client.heartbeat();
  const StatusSnapshot after = client.status();
  EXPECT_EQ(after.state, CoreState::enabled);
  EXPECT_EQ(after.setpoint, before.setpoint) << "nothing moved";
  EXPECT_EQ(after.fault, FaultCode::none) << after.fault_message();
  EXPECT_FALSE(client.start_program().accepted) << "no program was loaded";

  // The same chain unchanged is accepted: the refusal is the step's, not the chain's.
  chain[stepped].law.rate_in /= 1.5;
  const CommandReply unchanged = client.send_program(chain);
  EXPECT_TRUE(unchanged.accepted) << unchanged.message();
}

}  // namespace
}  // namespace archi
