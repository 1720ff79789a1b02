// archi-bench, program part: the continuous-path planner's throughput on the densest contour
// issue #13 names (chords of 0.05 mm), against the rate the core consumes them at 12 m/min
// (0.2 m/s / 0.05 mm = 4000 chords per second), the plan check of the blended result, and the
// same contour at the time-optimal feed; and planned in windows (archi-ctl run's planning), at
// its feed and at the time-optimal feed.
// Run: archi-bench --benchmark_filter='Contour' (BM_PlanThetaContour: moves where θ turns, at
// tangent joins and at corners).
#include <benchmark/benchmark.h>

#include <string>

#include "archi/config/machine_config.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/program/fastest_in_windows.hpp"
#include "archi/program/fastest_program.hpp"
#include "archi/program/plan_in_windows.hpp"
#include "archi/program/plan_program.hpp"
#include "contour_program.hpp"

namespace archi {
namespace {

constexpr double kChord_mm = 0.05;
constexpr double kFeed_mm_per_min = 12000.0;
constexpr double kConsumed = kFeed_mm_per_min / 60.0 / kChord_mm;  ///< chords per second

const Program& dense_contour() {
  static const Program program =
      parse_program(
          test::program_of(test::contour(50.0, kChord_mm, false), kFeed_mm_per_min, "G64 P0.02"))
          .value();
  return program;
}

// Chords planned per second (items_per_second), and that over the rate the core runs them.
void BM_PlanDenseContour(benchmark::State& state) {
  const Program& program = dense_contour();
  const Pose start(1.15, -0.55, 0.0);
  std::size_t segments = 0;
  for (auto _ : state) {
    const PlannedProgram planned = plan_program(program, start, ProgramPlanning{});
    segments = planned->segments.size();
    benchmark::DoNotOptimize(segments);
  }
  const auto chords = static_cast<double>(program.blocks.size() - 3);  // less G17…, G0, G1 F
  state.SetItemsProcessed(
      static_cast<std::int64_t>(static_cast<double>(state.iterations()) * chords));
  state.counters["segments"] = static_cast<double>(segments);
  state.counters["x_consumption"] =
      benchmark::Counter(chords / kConsumed, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PlanDenseContour)->Unit(benchmark::kMillisecond);

// The same contour planned in windows (plan_in_windows.hpp: each window planned with its
// lead-in and look-ahead, so more than once per chord) without the plan check.
void BM_PlanDenseContourInWindows(benchmark::State& state) {
  const Program& program = dense_contour();
  std::size_t segments = 0, windows = 0;
  for (auto _ : state) {
    WindowedPlanner planner(blocks_of(program), Pose(1.15, -0.55, 0.0), ProgramPlanning{},
                            std::nullopt);
    while (!planner.done()) benchmark::DoNotOptimize(planner.next().ok());
    segments = planner.committed();
    windows = planner.windows();
  }
  const auto chords = static_cast<double>(program.blocks.size() - 3);
  state.SetItemsProcessed(
      static_cast<std::int64_t>(static_cast<double>(state.iterations()) * chords));
  state.counters["segments"] = static_cast<double>(segments);
  state.counters["windows"] = static_cast<double>(windows);
  state.counters["x_consumption"] =
      benchmark::Counter(chords / kConsumed, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PlanDenseContourInWindows)->Unit(benchmark::kMillisecond);

// Moves where θ turns: 100 turns of a stadium of 40 mm lines and R10 mm half circles, C
// following the direction of travel (a θ window at each of its tangent joins), then 100 turns
// of a 20 mm square, C at 10 then 50 rad/m on alternate sides (each corner timed blended and
// stopped), F3000 G64 P0.05: moves planned per second.
const Program& theta_contour() {
  static const Program program = [] {
    std::string p = "G21 G90 G64 P0.05\nG0 X1150 Y-560 C0\nG1 F3000\n";
    auto deg = [](double c) { return std::to_string(c); };
    for (int turn = 0; turn < 100; ++turn) {
      const double c = 360.0 * turn;  // °
      p += "X1170 Y-560\nG3 X1170 Y-540 I0 J10 C" + deg(c + 180.0) +
           "\nG1 X1130 Y-540\nG3 X1130 Y-560 I0 J-10 C" + deg(c + 360.0) + "\nG1 X1150 Y-560\n";
    }
    const double slow = 10.0 * 20e-3 * 180.0 / kPi, fast = 5.0 * slow;  // ° per side
    for (int turn = 0; turn < 100; ++turn) {
      const double c = 36000.0 + 2.0 * (slow + fast) * turn;
      p += "X1170 C" + deg(c + slow) + "\nY-540 C" + deg(c + slow + fast) + "\nX1150 C" +
           deg(c + 2.0 * slow + fast) + "\nY-560 C" + deg(c + 2.0 * (slow + fast)) + "\n";
    }
    return parse_program(p + "M2\n").value();
  }();
  return program;
}

void BM_PlanThetaContour(benchmark::State& state) {
  const Program& program = theta_contour();
  std::size_t segments = 0;
  double motion = 0.0;
  for (auto _ : state) {
    const PlannedProgram planned = plan_program(program, Pose(1.15, -0.55, 0.0), ProgramPlanning{});
    segments = planned->segments.size();
    motion = planned->duration();
    benchmark::DoNotOptimize(segments);
  }
  const auto moves = static_cast<double>(program.blocks.size() - 4);  // less G21…, G0, G1 F, M2
  state.SetItemsProcessed(
      static_cast<std::int64_t>(static_cast<double>(state.iterations()) * moves));
  state.counters["segments"] = static_cast<double>(segments);
  state.counters["motion_s"] = motion;
}
BENCHMARK(BM_PlanThetaContour)->Unit(benchmark::kMillisecond);

// The core's plan check of the same blended contour (what program_commit waits for).
void BM_PlanCheckDenseContour(benchmark::State& state) {
  const MachineConfig config;
  const PlannedProgram planned =
      plan_program(dense_contour(), Pose(1.15, -0.55, 0.0), ProgramPlanning{});
  for (auto _ : state)
    benchmark::DoNotOptimize(check_plan(config.machine, config.control, planned->segments).ok);
  state.counters["motion_s"] = planned->duration();
}
BENCHMARK(BM_PlanCheckDenseContour)->Unit(benchmark::kMillisecond);

// The same contour at the time-optimal feed (fastest_program: the chain planner over every
// blended piece, the segments cut from it, and its plan check), per chord; the programmed
// plan above is its peer.
void BM_FastestDenseContour(benchmark::State& state) {
  const MachineConfig config;
  const Program& program = dense_contour();
  ProgramPlanning planning;
  planning.path = config.path;
  std::size_t segments = 0;
  double motion = 0.0;
  for (auto _ : state) {
    const FastestProgram fastest =
        fastest_program(program, Pose(1.15, -0.55, 0.0), planning, config.machine, config.control);
    segments = fastest.planned ? fastest.planned->segments.size() : 0;
    motion = fastest.planned ? fastest.planned->duration() : 0.0;
    benchmark::DoNotOptimize(segments);
  }
  const auto chords = static_cast<double>(program.blocks.size() - 3);
  state.SetItemsProcessed(
      static_cast<std::int64_t>(static_cast<double>(state.iterations()) * chords));
  state.counters["segments"] = static_cast<double>(segments);
  state.counters["segments_per_s"] = benchmark::Counter(
      static_cast<double>(segments), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["motion_s"] = motion;
}
BENCHMARK(BM_FastestDenseContour)->Unit(benchmark::kMillisecond);

// The same at the time-optimal feed in windows (fastest_in_windows.hpp, archi-ctl run's
// planning): each window planned with its lead-in and look-ahead, and its committed part
// checked as the core checks it (fastest_program checks the whole once too).
void BM_FastestDenseContourInWindows(benchmark::State& state) {
  const MachineConfig config;
  const Program& program = dense_contour();
  ProgramPlanning planning;
  planning.path = config.path;
  std::size_t segments = 0, windows = 0;
  double motion = 0.0;
  int replans = 0;
  for (auto _ : state) {
    WindowedFastestPlanner planner(blocks_of(program), Pose(1.15, -0.55, 0.0), planning,
                                   LimitCheck{config.machine, config.control, {}});
    while (!planner.done()) benchmark::DoNotOptimize(planner.next().ok());
    segments = planner.committed();
    windows = planner.windows();
    replans = planner.replans();
    motion = planner.duration();
  }
  const auto chords = static_cast<double>(program.blocks.size() - 3);
  state.SetItemsProcessed(
      static_cast<std::int64_t>(static_cast<double>(state.iterations()) * chords));
  state.counters["segments"] = static_cast<double>(segments);
  state.counters["segments_per_s"] = benchmark::Counter(
      static_cast<double>(segments), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["windows"] = static_cast<double>(windows);
  state.counters["replans"] = replans;
  state.counters["motion_s"] = motion;
}
BENCHMARK(BM_FastestDenseContourInWindows)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace archi
