// The time-optimal feed planned in windows (fastest_in_windows.hpp) against fastest_program(),
// which plans each run whole: on programs both can plan, the committed motion passes every
// line's end at the same pose, time and speed, ends at the same time, and its plan check finds
// the same peaks; wherever the windows' ends fall (a dense contour cut every few hundred
// segments, runs between stops, corners, dwells, θ turns, feed changes). And the segments held
// stay bounded however long the program.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/program/fastest_in_windows.hpp"
#include "archi/program/fastest_program.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"
#include "contour_program.hpp"

namespace archi {
namespace {

const std::filesystem::path kPrograms =
    std::filesystem::path(ARCHI_SOURCE_DIR) / "resources/programs";
const Pose kHome(1.15, -0.55, 0.0);

/// "The same motion": the windows' plans are the whole run's on the same grid, but each on its
/// own s from 0 to 1 (the window's length, not the run's), and its pieces are cut every 2 ms
/// from the window's start, not the run's: the LPs of TOPP-RA round differently, and the
/// quintic pieces between knots placed elsewhere follow the same smoothed feed to within
/// their own interpolation error (about 1e-7 of the speed at 2 ms knots).
constexpr double kSameTime = 1e-6;   ///< s: where a line ends, and the motion's end
constexpr double kSameSpeed = 1e-5;  ///< m/s at a line's end (the core's join: 1e-4)
constexpr double kSamePose = 1e-9;   ///< m and rad: a line's end
constexpr double kSamePeak = 1e-3;   ///< of the peak drive speed and forces

struct Windowed {
  std::vector<Segment> segments;
  PlanVerdict verdict;
  std::size_t windows = 0, most_segments = 0;
  double duration = 0.0;
  Pose end = Pose::Zero();
};

Windowed fastest_in_windows(const Program& program, const ProgramPlanning& planning,
                            const MachineConfig& config, FastestWindowSizes sizes) {
  WindowedFastestPlanner planner(blocks_of(program), kHome, planning,
                                 LimitCheck{config.machine, config.control, {}}, sizes);
  Windowed w;
  while (!planner.done()) {
    const ProgramResult<std::span<const Segment>> part = planner.next();
    EXPECT_TRUE(part.ok()) << (part.ok() ? "" : to_string(part.error()));
    if (!part) break;
    w.segments.insert(w.segments.end(), part->begin(), part->end());
  }
  EXPECT_EQ(planner.committed(), w.segments.size());
  w.verdict = planner.verdict();
  w.windows = planner.windows();
  w.most_segments = planner.most_segments();
  w.duration = planner.duration();
  w.end = planner.end();
  return w;
}

/// Where the motion leaves each line: the time, the pose and the speed at the end of the last
/// piece of each line in turn.
struct LineEnd {
  int line = 0;
  double time = 0.0, speed = 0.0;
  Pose at = Pose::Zero();
};
std::vector<LineEnd> line_ends(const std::vector<Segment>& motion) {
  std::vector<LineEnd> ends;
  double t = 0.0;
  for (std::size_t k = 0; k < motion.size(); ++k) {
    t += motion[k].duration;
    if (k + 1 < motion.size() && motion[k + 1].source_line == motion[k].source_line) continue;
    ends.push_back({motion[k].source_line, t,
                    sample(motion[k], motion[k].duration).velocity.head<2>().norm(),
                    motion[k].end});
  }
  return ends;
}

/// The largest differences, windowed against whole.
struct Differences {
  double time = 0.0, speed = 0.0, pose = 0.0, duration = 0.0, peak = 0.0;
};

::testing::AssertionResult same_motion(const Windowed& w, const FastestProgram& whole,
                                       Differences& d) {
  const std::vector<Segment>& motion = whole.planned->segments;
  const std::vector<LineEnd> a = line_ends(w.segments), b = line_ends(motion);
  if (a.size() != b.size())
    return ::testing::AssertionFailure()
           << "the windows leave " << a.size() << " lines, the whole " << b.size();
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].line != b[k].line)
      return ::testing::AssertionFailure()
             << "line end " << k << ": line " << a[k].line << " against " << b[k].line;
    d.time = std::max(d.time, std::abs(a[k].time - b[k].time));
    d.speed = std::max(d.speed, std::abs(a[k].speed - b[k].speed));
    d.pose = std::max(d.pose, (a[k].at - b[k].at).cwiseAbs().maxCoeff());
    if (d.time > kSameTime || d.speed > kSameSpeed || d.pose > kSamePose)
      return ::testing::AssertionFailure()
             << "line " << a[k].line << " ends " << a[k].time - b[k].time << " s later, at "
             << a[k].speed - b[k].speed << " m/s more, "
             << (a[k].at - b[k].at).cwiseAbs().maxCoeff() << " m or rad away";
  }
  d.duration = std::abs(w.duration - motion_duration(motion));
  if (d.duration > kSameTime)
    return ::testing::AssertionFailure() << "it takes " << d.duration << " s longer or shorter";
  const double peaks[][2] = {{w.verdict.peak_drive_speed, whole.verdict.peak_drive_speed},
                             {w.verdict.peak_drive_force, whole.verdict.peak_drive_force},
                             {w.verdict.peak_ramp_force, whole.verdict.peak_ramp_force}};
  for (const auto& p : peaks) {
    d.peak = std::max(d.peak, std::abs(p[0] - p[1]) / p[1]);
    if (d.peak > kSamePeak)
      return ::testing::AssertionFailure() << "a peak of " << p[0] << " against " << p[1];
  }
  if ((w.end - motion.back().end).norm() > kSamePose)
    return ::testing::AssertionFailure() << "it ends elsewhere";
  return ::testing::AssertionSuccess();
}

/// Windowed against whole for several window sizes, the smallest cutting a run every few
/// dozen segments, each window's context as long as R asks (and at least 4 segments);
/// the largest differences printed.
void expect_same_as_whole(const std::string& name, const Program& program) {
  const MachineConfig config;
  ProgramPlanning planning;
  planning.path = config.path;
  const FastestProgram whole =
      fastest_program(program, kHome, planning, config.machine, config.control);
  ASSERT_TRUE(whole.planned.ok()) << to_string(whole.planned.error());
  ASSERT_TRUE(whole.verdict.ok) << whole.verdict.reason;
  for (const std::size_t committed : {std::size_t{40}, std::size_t{300}, std::size_t{2048}}) {
    SCOPED_TRACE(name + ", windows of " + std::to_string(committed) + " segments");
    FastestWindowSizes sizes;
    sizes.committed_segments = committed;
    sizes.context_segments = 4;  // R decides (a window ended at rest in a blend of a few µm
                                 // can plan a rest inside it, as a whole run can)
    sizes.path.committed_blocks = committed / 2 + 1;
    const Windowed w = fastest_in_windows(program, planning, config, sizes);
    EXPECT_TRUE(w.verdict.ok) << w.verdict.reason;
    Differences d;
    EXPECT_TRUE(same_motion(w, whole, d));
    std::printf(
        "%s, %zu-segment windows: %zu windows, %zu segments held at most; largest differences: "
        "line end %.2g s, %.2g m/s, %.2g m; duration %.2g s of %.3f s; peaks %.2g\n",
        name.c_str(), committed, w.windows, w.most_segments, d.time, d.speed, d.pose, d.duration,
        motion_duration(whole.planned->segments), d.peak);
  }
}

Program parsed(const std::string& text) {
  const ParsedProgram p = parse_program(text);
  EXPECT_TRUE(p.ok()) << (p.ok() ? "" : to_string(p.error()));
  return p.ok() ? p.value() : Program{};
}

/// cam-contour.ngc cut `rounds` times over without a stop (make-cam-contour.py --rounds), its
/// N words left out.
std::string cam_contour(int rounds) {
  std::ifstream file(kPrograms / "cam-contour.ngc");
  std::vector<std::string> before, chords, after;
  for (std::string line; std::getline(file, line);) {
    if (line.rfind('N', 0) == 0) line = line.substr(line.find(' ') + 1);
    const bool chord = line.rfind("X", 0) == 0;
    (chord ? chords : chords.empty() ? before : after).push_back(line);
  }
  std::ostringstream p;
  for (const std::string& line : before) p << line << "\n";
  for (int r = 0; r < rounds; ++r)
    for (const std::string& line : chords) p << line << "\n";
  for (const std::string& line : after) p << line << "\n";
  return p.str();
}

/// A contour of `rounds` laps of a 30 mm circle in 0.15 mm chords at `feed_mm_per_min`: one
/// run of about 1250 segments a lap.
Program laps(int rounds, double feed_mm_per_min) {
  const std::vector<Eigen::Vector2d> lap = test::contour(30.0, 0.15, false);
  std::ostringstream p;
  p.precision(10);
  p << "G17 G21 G90 G64\nG0 X" << lap[0].x() * 1e3 << " Y" << lap[0].y() * 1e3 << " C0\nG1 F"
    << feed_mm_per_min << "\n";
  for (int r = 0; r < rounds; ++r)
    for (std::size_t k = 1; k < lap.size(); ++k)
      p << "X" << lap[k].x() * 1e3 << " Y" << lap[k].y() * 1e3 << "\n";
  p << "M2\n";
  return parsed(p.str());
}

// Three tests, not one, so that CTest runs them side by side.
TEST(FastestInWindows, TheDenseCamContourIsTheWholePlan) {
  const ParsedProgram program = load_program(kPrograms / "cam-contour.ngc");
  ASSERT_TRUE(program.ok());
  expect_same_as_whole("cam-contour.ngc", *program);
}

TEST(FastestInWindows, TheDenseCamContourThreeTimesRoundIsTheWholePlan) {
  expect_same_as_whole("cam-contour.ngc 3 times round", parsed(cam_contour(3)));
}

TEST(FastestInWindows, AFastCircleWhoseStoppingDistanceSpansManyChordsIsTheWholePlan) {
  // At 0.2 m/s the stopping distance and the smoothing's reach are 50 chords and more.
  expect_same_as_whole("30 mm circle at F12000, 2 laps", laps(2, 12000.0));
}

TEST(FastestInWindows, ProgramsWithStopsCornersAndDwellsAreTheWholePlan) {
  const ParsedProgram pocket = load_program(kPrograms / "contour-pocket.ngc");
  ASSERT_TRUE(pocket.ok());
  expect_same_as_whole("contour-pocket.ngc", *pocket);
  // Sharp corners blended (G64) and exact (G61), a dwell, θ turning along the moves and alone,
  // feed changes from line to line, a rapid between.
  std::ostringstream p;
  p << "G17 G21 G90 G64 P0.05\nG0 X1100 Y-600 C0\n";
  for (int round = 0; round < 3; ++round) {
    p << "G1 X1200 F" << 3000 + 2000 * round << "\nY-500\nX1100 F4000\n";
    p << (round == 1 ? "G61\n" : "G64 P0.05\n") << "Y-600\nG61\nG4 P0.05\nG1 C-10 F900\nC0\n";
    p << "G64 P0.02\nG2 X1150 Y-550 R50 F5000\nG1 X1160 Y-560\nX1170 Y-550\nX1180 Y-560\n";
    p << "X1190 Y-550\nG0 X1100 Y-600\n";
  }
  p << "M2\n";
  expect_same_as_whole("stops, corners and dwells", parsed(p.str()));
}

TEST(FastestInWindows, SharpCornersOfADenseSquareAreTheWholePlan) {
  expect_same_as_whole(
      "dense square, G64 P0.2",
      parsed(test::program_of(test::contour(40.0, 1.0, true), 3000.0, "G64 P0.2")));
}

// A refusal comes back as fastest_program's does: its code, and a segment of the same line.
TEST(FastestInWindows, ALineOutOfReachIsRefusedOnItsLine) {
  const MachineConfig config;
  const Program program = parsed("G21 G90 G64\nG1 X1150 Y-550 C0 F6000\nG1 X4000 F6000\nM2\n");
  ProgramPlanning planning;
  planning.path = config.path;
  const Windowed w = fastest_in_windows(program, planning, config, {});
  EXPECT_FALSE(w.verdict.ok);
  EXPECT_EQ(w.verdict.code, PlanRefusal::workspace) << w.verdict.reason;
  ASSERT_GE(w.verdict.segment, 0);
  ASSERT_LT(static_cast<std::size_t>(w.verdict.segment), w.segments.size());
  EXPECT_EQ(w.segments[static_cast<std::size_t>(w.verdict.segment)].source_line, 3);
}

// Four times the laps, the same segments held at most: the window, not the program.
TEST(FastestInWindows, TheSegmentsHeldDoNotGrowWithTheProgram) {
  const MachineConfig config;
  ProgramPlanning planning;
  planning.path = config.path;
  FastestWindowSizes sizes;
  sizes.committed_segments = 500;
  sizes.path.committed_blocks = 256;
  const Windowed two = fastest_in_windows(laps(2, 3000.0), planning, config, sizes);
  const Windowed eight = fastest_in_windows(laps(8, 3000.0), planning, config, sizes);
  EXPECT_TRUE(eight.verdict.ok) << eight.verdict.reason;
  std::printf("laps: 2 in %zu windows, %zu segments held; 8 in %zu, %zu held\n", two.windows,
              two.most_segments, eight.windows, eight.most_segments);
  EXPECT_GT(eight.windows, 3 * two.windows);
  EXPECT_LE(eight.most_segments, two.most_segments + sizes.path.committed_blocks);
}

}  // namespace
}  // namespace archi
