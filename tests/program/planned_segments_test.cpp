// The planning thread of archi-ctl run and the console (archi/program/planned_segments.hpp)
// against the whole program planned at once: a consumer taking parts gets every segment in
// order, the whole program's; the thread plans no further ahead than kPlannedAhead and one
// window, and waits there; and the source can be dropped mid-program without waiting for the
// rest to be planned.
#include "archi/program/planned_segments.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "archi/program/parse_program.hpp"
#include "contour_program.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;

const Pose kHome(1.15, -0.55, 0.0);
constexpr WindowSizes kWindows{500, 16};
/// Segments a window of kWindows commits at most: a blend and the two moves' ends per block.
constexpr std::size_t kMostPerWindow = 3 * 500;

/// `rounds` times round a circle of 0.1 mm chords: about 1,900 segments a round.
Program dense_contour(int rounds) {
  const std::vector<Eigen::Vector2d> points = test::contour(30.0, 0.1, false);
  std::ostringstream p;
  p.precision(10);
  p << "G17 G21 G90 G64 P0.02\nG0 X" << points[0].x() * 1e3 << " Y" << points[0].y() * 1e3
    << " C0\nG1 F3000\n";
  for (int r = 0; r < rounds; ++r)
    for (std::size_t k = 1; k < points.size(); ++k)
      p << "X" << points[k].x() * 1e3 << " Y" << points[k].y() * 1e3 << "\n";
  p << "M2\n";
  const ParsedProgram parsed = parse_program(p.str());
  EXPECT_TRUE(parsed.ok()) << (parsed.ok() ? "" : to_string(parsed.error()));
  return parsed.ok() ? parsed.value() : Program{};
}

std::vector<Segment> whole(const Program& program) {
  const PlannedProgram planned = plan_program(program, kHome, {});
  EXPECT_TRUE(planned.ok()) << (planned.ok() ? "" : to_string(planned.error()));
  return planned.ok() ? planned->segments : std::vector<Segment>{};
}

TEST(PlannedSegments, APartTakerGetsTheWholeProgramsSegmentsAndThePlanningWaitsAhead) {
  const Program program = dense_contour(12);
  const std::vector<Segment> reference = whole(program);
  ASSERT_GT(reference.size(), kPlannedAhead + 2 * kMostPerWindow);
  std::vector<Segment> seen;  // through the `sent` callback
  PlannedSegments source(
      WindowedPlanner(blocks_of(program), kHome, {}, std::nullopt, kWindows), reference.size(),
      [&](std::span<const Segment> part) { seen.insert(seen.end(), part.begin(), part.end()); });
  EXPECT_EQ(source.size(), reference.size());
  // Nothing taken: the thread plans up to its bound and stops there.
  std::size_t ahead = 0;
  ASSERT_TRUE([&] {
    const auto end = std::chrono::steady_clock::now() + 30s;
    while (std::chrono::steady_clock::now() < end) {
      if ((ahead = source.ready(0)) >= kPlannedAhead) return true;
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }()) << "planned "
       << ahead << " ahead in 30 s";
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(source.ready(0), ahead) << "the planning went on with nothing taken";
  EXPECT_LT(ahead, kPlannedAhead + kMostPerWindow);
  EXPECT_EQ(source.ready(1), 0u) << "ready from a segment that is not the next";
  EXPECT_TRUE(source.take(1, 10).empty()) << "a part taken out of order";

  std::vector<Segment> taken;
  std::size_t most_ahead = 0;
  while (taken.size() < reference.size()) {
    const std::span<const Segment> part = source.take(taken.size(), 700);
    ASSERT_FALSE(part.empty()) << "nothing after " << taken.size() << " segments";
    taken.insert(taken.end(), part.begin(), part.end());
    most_ahead = std::max(most_ahead, source.ready(taken.size()));
  }
  EXPECT_FALSE(source.error().has_value());
  EXPECT_LT(most_ahead, kPlannedAhead + kMostPerWindow);
  ASSERT_EQ(taken.size(), reference.size());
  ASSERT_EQ(seen.size(), taken.size());
  for (std::size_t k = 0; k < taken.size(); ++k) {
    SCOPED_TRACE("segment " + std::to_string(k));
    EXPECT_EQ(taken[k].source_line, reference[k].source_line);
    // The whole plan times a run from its start, a window from its own (plan_in_windows_test
    // has the reasons): over this longer run durations differed by up to 1.02e-11 s and θ by
    // 1.06e-12 rad. 1e-10 (m, rad, s) is still far below anything the machine shows.
    EXPECT_LE((taken[k].start - reference[k].start).norm(), 1e-10);
    EXPECT_LE((taken[k].end - reference[k].end).norm(), 1e-10);
    EXPECT_NEAR(taken[k].duration, reference[k].duration, 1e-10);
    EXPECT_EQ(seen[k].source_line, taken[k].source_line);
    if (HasFailure()) break;
  }
}

TEST(PlannedSegments, DroppedMidProgramItStopsPlanning) {
  const Program program = dense_contour(12);
  const auto started = std::chrono::steady_clock::now();
  {
    PlannedSegments source(WindowedPlanner(blocks_of(program), kHome, {}, std::nullopt, kWindows),
                           20000, nullptr);
    ASSERT_EQ(source.take(0, 100).size(), 100u);
  }  // joins the planning thread: no hang, whatever it was doing
  std::cout << "[measured] dropped after one part: "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()
            << " s\n";
}

}  // namespace
}  // namespace archi
