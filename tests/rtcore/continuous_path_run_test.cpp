// A dense CAM-like contour through a real archi-rtcore (--plant sim), measured on its
// telemetry: the setpoint's distance from the programmed polyline (brute force over every
// chord), the feed achieved, no stop inside the contour, the drive forces and speeds within
// their limits, and the nacelle's own tracking. Prints what it measured ("[measured] ...").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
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

/// Starts a core, plans `program` from where it holds with `config`'s path settings, runs it
/// to its end without a fault and gives its telemetry and how many segments the plan had.
void run_through_core(const MachineConfig& config, const std::string& program,
                      std::vector<TelemetrySample>& samples, std::size_t& segments) {
  const std::string shm = test::unique_shm_name();
  auto core = test::start_core(shm, {"--config", default_config()});
  CoreClient client = test::connect_when_up(shm);
  ASSERT_TRUE(client.enable().accepted);
  ASSERT_TRUE(test::wait_status(client, 2s, test::holding));
  ProgramPlanning planning;
  planning.path = config.path;
  const PlannedProgram planned =
      plan_program(parse_program(program), from_wire(client.status().setpoint), planning);
  ASSERT_TRUE(planned.ok()) << planned.error().message;
  segments = planned->segments.size();
  const CommandReply loaded = client.send_program(planned->segments);
  ASSERT_TRUE(loaded.accepted) << loaded.message();
  client.skip_telemetry();
  ASSERT_TRUE(client.start_program().accepted);
  bool moved = false;
  samples = test::collect(client, 30s, [&](const TelemetrySample& s) {
    moved = moved || s.state == CoreState::moving;
    return moved && s.state == CoreState::enabled;
  });
  ASSERT_TRUE(moved);
  ASSERT_EQ(samples.back().state, CoreState::enabled) << "the program ran to its end";
  EXPECT_EQ(client.status().fault, FaultCode::none) << client.status().fault_message();
}

TEST(ContinuousPathRun, DenseCircleThroughTheCoreStaysWithinTheToleranceAtTheFeed) {
  const MachineConfig config = load_machine_config(default_config());
  const auto points = test::contour(50.0, 0.1, false);
  const double feed_mm_per_min = 12000.0, tolerance_mm = 0.02;
  const double feed = feed_mm_per_min / 60000.0;
  std::vector<TelemetrySample> samples;
  std::size_t segments = 0;
  ASSERT_NO_FATAL_FAILURE(run_through_core(
      config, test::program_of(points, feed_mm_per_min, "G64 P0.02"), samples, segments));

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
            << feed_mm_per_min << " G64 P" << tolerance_mm << ", " << segments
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

/// A join where θ turns at different rates on its two moves, run through a real core from
/// `program` (a rapid to `a` at C0, then the two moves): the setpoint's distance from the
/// programmed moves (`distance`), the lowest speed within 1 mm of the join, θ's range and the
/// largest change of θ's rate from one tick to the next.
struct JoinRun {
  double deviation = 0.0, join_speed = 1e9, theta_low = 1e9, theta_high = -1e9;
  double rate_change = 0.0, rate_bound = 0.0, duration = 0.0;
  std::size_t segments = 0;
};

/// "[measured] WHAT, through the core: N segments, through the join at ... mm/min, ...": the
/// figures of a run, the path it keeps to named `path`.
void print_measured(const std::string& what, const std::string& path, const JoinRun& r) {
  std::cout << "[measured] " << what << ", through the core: " << r.segments
            << " segments, through the join at " << r.join_speed * 60000.0
            << " mm/min, setpoint within " << r.deviation * 1e3 << " mm of " << path << ", θ in ["
            << r.theta_low << ", " << r.theta_high << "] rad, largest change of θ's rate in a tick "
            << r.rate_change << " rad/s (bound " << r.rate_bound << "), " << r.duration
            << " s from the first move's start to rest\n";
}

template <class Distance>
JoinRun run_theta_join(const std::string& program, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& join, Distance distance) {
  const MachineConfig config = load_machine_config(default_config());
  JoinRun r;
  std::vector<TelemetrySample> samples;
  run_through_core(config, program, samples, r.segments);
  if (::testing::Test::HasFatalFailure()) return r;
  // From the first sample at the first move's start (the rapid before it ends there at rest).
  auto first = std::find_if(samples.begin(), samples.end(), [&](const TelemetrySample& s) {
    return s.state == CoreState::moving &&
           (Eigen::Vector2d(s.desired[0], s.desired[1]) - a).norm() < 1e-7 &&
           std::abs(s.desired[2]) < 1e-9;
  });
  EXPECT_NE(first, samples.end());
  if (first == samples.end()) return r;
  for (auto it = first; it != samples.end(); ++it) {
    const Eigen::Vector2d desired(it->desired[0], it->desired[1]);
    r.deviation = std::max(r.deviation, distance(desired));
    if ((desired - join).norm() < 1e-3)
      r.join_speed =
          std::min(r.join_speed, std::hypot(it->desired_velocity[0], it->desired_velocity[1]));
    r.theta_low = std::min(r.theta_low, it->desired[2]);
    r.theta_high = std::max(r.theta_high, it->desired[2]);
    if (it != first)
      r.rate_change = std::max(r.rate_change,
                               std::abs(it->desired_velocity[2] - (it - 1)->desired_velocity[2]));
  }
  r.duration = samples.back().time - first->time;
  // θ̈ ≤ α: its rate changes by at most α times the trajectory's tick (the control period) from
  // one tick to the next; a step at a join would be far more.
  r.rate_bound = 1.05 * config.path.angular_acceleration * config.control.period;
  return r;
}

double to_line(const Eigen::Vector2d& q, const Eigen::Vector2d& p0, const Eigen::Vector2d& p1) {
  const Eigen::Vector2d d = p1 - p0;
  const double u = std::clamp((q - p0).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (q - p0 - u * d).norm();
}

// A real corner (40°) where θ turns at different rates on the two moves (10 then 30 rad/m):
// blended with θ carried across it by its own law (faster here than a stop), accepted by the
// core and run without stopping, θ's rate continuous tick by tick.
TEST(ContinuousPathRun, ACornerWhereThetaTurnsIsBlendedAndRunThroughTheCore) {
  const double tolerance = 0.05e-3, feed = 0.05;  // G64 P0.05, F3000
  const double angle = 40.0 * kPi / 180.0;
  const Eigen::Vector2d a(1.130, -0.550), corner(1.150, -0.550);
  const Eigen::Vector2d b = corner + 20e-3 * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  const double theta_corner = 0.2, theta_end = 0.8;  // rad
  std::ostringstream program;
  program.precision(10);
  program << "G17 G21 G90 G64 P0.05\nG0 X1130 Y-550 C0\nG1 F3000 X1150 Y-550 C"
          << theta_corner * 180.0 / kPi << "\nX" << b.x() * 1e3 << " Y" << b.y() * 1e3 << " C"
          << theta_end * 180.0 / kPi << "\nM2\n";
  const JoinRun r = run_theta_join(program.str(), a, corner, [&](const Eigen::Vector2d& q) {
    return std::min(to_line(q, a, corner), to_line(q, corner, b));
  });
  ASSERT_FALSE(HasFatalFailure());
  print_measured("40° corner, θ at 10 then 30 rad/m, F3000 G64 P0.05", "the programmed lines", r);
  EXPECT_GT(r.join_speed, 0.05 * feed) << "through the corner without stopping";
  EXPECT_LE(r.deviation, tolerance + 1e-9);
  EXPECT_GE(r.deviation, 0.3 * tolerance) << "blended";
  EXPECT_GE(r.theta_low, -1e-9);
  EXPECT_LE(r.theta_high, theta_end + 1e-9);
  EXPECT_LE(r.rate_change, r.rate_bound) << "θ's rate continuous: no step at a join";
}

// A line into a tangent arc R20 mm, θ at 10 then 40 rad/m (a G1 into a G3 as CAM writes them,
// C at another rate): no blend in X, Y, θ's rate carried across the join by its window, run
// through the core without slowing, θ's rate continuous tick by tick.
TEST(ContinuousPathRun, ATangentJoinWhereThetaChangesRateRunsThroughTheCoreWithoutAStop) {
  const double feed = 0.05, r_arc = 20e-3;  // F3000
  const Eigen::Vector2d a(1.130, -0.550), join(1.150, -0.550), centre(1.150, -0.530);
  const double theta_join = 0.2, theta_end = 0.2 + 40.0 * r_arc * kPi / 2.0;  // rad
  std::ostringstream program;
  program.precision(10);
  program << "G17 G21 G90 G64 P0.02\nG0 X1130 Y-550 C0\nG1 F3000 X1150 Y-550 C"
          << theta_join * 180.0 / kPi << "\nG3 X1170 Y-530 I0 J20 C" << theta_end * 180.0 / kPi
          << "\nM2\n";
  const JoinRun r = run_theta_join(program.str(), a, join, [&](const Eigen::Vector2d& q) {
    const Eigen::Vector2d w = q - centre;  // on the quarter circle below and right of it
    const double to_arc = w.x() >= -1e-9 && w.y() <= 1e-9 ? std::abs(w.norm() - r_arc) : 1e9;
    return std::min(to_line(q, a, join), to_arc);
  });
  ASSERT_FALSE(HasFatalFailure());
  print_measured("line into a tangent arc R20 mm, θ at 10 then 40 rad/m, F3000 G64 P0.02",
                 "the programmed line and arc", r);
  EXPECT_GE(r.join_speed, 0.99 * feed) << "through the join at the feed";
  EXPECT_LE(r.deviation, 1e-6) << "tangent: nothing cut (the arc's centre rounded to 1 nm)";
  EXPECT_GE(r.theta_low, -1e-9);
  EXPECT_LE(r.theta_high, theta_end + 1e-9);
  EXPECT_LE(r.rate_change, r.rate_bound) << "θ's rate continuous: no step at a join";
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
