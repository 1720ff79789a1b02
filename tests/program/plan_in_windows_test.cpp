// Planning in windows (plan_in_windows.hpp) against planning the whole program at once: for
// programs that fit both ways, the committed segments are the whole program's, wherever the
// windows' ends fall (in a blend, in a θ window, in a G61 / G64 mix, in a rapid or a dwell,
// after a work offset change), within the drives' limits too; and the blocks held stay
// bounded however long the program.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/program/parse_program.hpp"
#include "archi/program/plan_in_windows.hpp"
#include "archi/program/plan_within_limits.hpp"
#include "archi/trajectory/path.hpp"
#include "contour_program.hpp"

namespace archi {
namespace {

const std::filesystem::path kPrograms =
    std::filesystem::path(ARCHI_SOURCE_DIR) / "resources/programs";
const Pose kHome(1.15, -0.55, 0.0);
/// "The same segment": what the whole program's own rounding leaves. It plans a run in the
/// time since the run's start, a window in the time since the window's: the feed's
/// acceleration, a difference of speeds over the smoothing time, rounds to some 1e-10 m/s², and
/// the instants where pieces end are found by bisection to 1e-12 s; θ in a corner's window is
/// a cubic evaluated at fractions that round differently.
struct Tolerance {
  const char* name;
  double most;
};
constexpr Tolerance kSame[] = {{"start x, y (m)", 1e-12},
                               {"end x, y (m)", 1e-12},
                               {"start θ (rad)", 1e-11},
                               {"end θ (rad)", 1e-11},
                               {"centre (m)", 1e-12},
                               {"duration (s)", 1e-11},
                               {"speed in (m/s)", 1e-11},
                               {"speed out (m/s)", 1e-11},
                               {"acceleration in (m/s²)", 1e-9},
                               {"acceleration out (m/s²)", 1e-9},
                               {"bend in (rad)", 1e-11},
                               {"bend out (rad)", 1e-11}};

MachineConfig default_config() {
  return load_machine_config(std::filesystem::path(ARCHI_SOURCE_DIR) / "resources/archi.toml");
}

struct Windowed {
  std::vector<Segment> segments;
  std::size_t windows = 0, most_blocks = 0;
  PlanVerdict verdict;
  Pose end = Pose::Zero();
  WorkOffsets offsets{};
};

Windowed plan_windowed(const Program& program, const ProgramPlanning& planning,
                       const std::optional<LimitCheck>& limits, WindowSizes sizes) {
  WindowedPlanner planner(blocks_of(program), kHome, planning, limits, sizes);
  Windowed w;
  while (!planner.done()) {
    const ProgramResult<std::span<const Segment>> part = planner.next();
    EXPECT_TRUE(part.ok()) << (part.ok() ? "" : to_string(part.error()));
    if (!part) break;
    w.segments.insert(w.segments.end(), part->begin(), part->end());
  }
  EXPECT_EQ(planner.committed(), w.segments.size());
  w.windows = planner.windows();
  w.most_blocks = planner.most_blocks();
  w.verdict = planner.verdict();
  w.end = planner.end();
  w.offsets = planner.work_offsets();
  return w;
}

/// m/s and m/s² along the path of a path-law rate ds/dτ, d²s/dτ² (the law is normalised by
/// the segment's length: its rates, not the motion, are sensitive to rounding on a short one).
double speed(const Segment& s, double rate) { return rate * path_length(s) / s.duration; }
double acceleration(const Segment& s, double rate) {
  return rate * path_length(s) / (s.duration * s.duration);
}

/// Whether two chains have the same segments: in number, kind, law, line and spindle, and in
/// every number within kSame.
::testing::AssertionResult same(const std::vector<Segment>& a, const std::vector<Segment>& b) {
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << a.size() << " segments against " << b.size();
  double most[std::size(kSame)] = {};
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Segment &x = a[k], &y = b[k];
    if (x.kind != y.kind || x.profile != y.profile || x.source_line != y.source_line ||
        x.direction != y.direction || x.spindle != y.spindle || x.spindle_rpm != y.spindle_rpm)
      return ::testing::AssertionFailure() << "segment " << k << " (line " << x.source_line
                                           << ") differs in kind, law, line or spindle";
    const double d[] = {
        (x.start - y.start).head<2>().cwiseAbs().maxCoeff(),
        (x.end - y.end).head<2>().cwiseAbs().maxCoeff(),
        std::abs(x.start.z() - y.start.z()),
        std::abs(x.end.z() - y.end.z()),
        x.kind == SegmentKind::arc ? (x.center - y.center).cwiseAbs().maxCoeff() : 0.0,
        std::abs(x.duration - y.duration),
        std::abs(speed(x, x.law.rate_in) - speed(y, y.law.rate_in)),
        std::abs(speed(x, x.law.rate_out) - speed(y, y.law.rate_out)),
        std::abs(acceleration(x, x.law.acceleration_in) - acceleration(y, y.law.acceleration_in)),
        std::abs(acceleration(x, x.law.acceleration_out) - acceleration(y, y.law.acceleration_out)),
        std::abs(x.theta.bend_in - y.theta.bend_in),
        std::abs(x.theta.bend_out - y.theta.bend_out)};
    for (std::size_t f = 0; f < std::size(kSame); ++f) {
      most[f] = std::max(most[f], d[f]);
      if (d[f] > kSame[f].most)
        return ::testing::AssertionFailure()
               << "segment " << k << " of " << a.size() << " (line " << x.source_line
               << "): " << kSame[f].name << " differs by " << d[f];
    }
  }
  ::testing::AssertionResult ok = ::testing::AssertionSuccess();
  for (std::size_t f = 0; f < std::size(kSame); ++f) ok << kSame[f].name << " " << most[f] << "  ";
  std::cout << "  largest differences: " << ok.message() << "\n";
  return ok;
}

Program parsed(const std::string& text) {
  const ParsedProgram p = parse_program(text);
  EXPECT_TRUE(p.ok()) << (p.ok() ? "" : to_string(p.error()));
  return p.ok() ? p.value() : Program{};
}

/// Whole against windowed for several window sizes, the smallest putting a window's end at
/// nearly every block.
void expect_same_as_whole(const Program& program, const ProgramPlanning& planning = {}) {
  const PlannedProgram whole = plan_program(program, kHome, planning);
  ASSERT_TRUE(whole.ok()) << to_string(whole.error());
  for (const std::size_t w : {std::size_t{1}, std::size_t{7}, std::size_t{40}, std::size_t{500}}) {
    SCOPED_TRACE("window of " + std::to_string(w) + " blocks");
    const Windowed windowed = plan_windowed(program, planning, std::nullopt, {w, 4});
    EXPECT_TRUE(same(windowed.segments, whole->segments));
    EXPECT_LE((windowed.end - whole->end).norm(), 1e-12);
    EXPECT_EQ(windowed.offsets.active, whole->work_offsets.active);
    EXPECT_LE((windowed.offsets.shift() - whole->work_offsets.shift()).norm(), 1e-12);
  }
}

std::string read(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(PlanInWindows, TheExampleProgramsAsWhole) {
  for (const char* name :
       {"cam-contour.ngc", "contour-pocket.ngc", "full-turn.ngc", "paper-move.ngc"}) {
    SCOPED_TRACE(name);
    expect_same_as_whole(parsed(read(kPrograms / name)));
  }
}

TEST(PlanInWindows, ADenseContourWhereThetaTurnsAsWhole) {
  // Chords of a circle, C turning along them: a θ window at every corner, sharp corners of a
  // square among them.
  std::ostringstream p;
  p.precision(10);
  p << "G21 G90 G64 P0.02\nG0 X1150 Y-600 C0\nG1 F1200\n";
  const auto points = test::contour(30.0, 0.4, false);
  for (std::size_t k = 1; k < points.size(); ++k)
    p << "X" << points[k].x() * 1e3 << " Y" << points[k].y() * 1e3 << " C"
      << (k % 50 < 25 ? 0.2 : -0.1) * static_cast<double>(k % 50) << "\n";
  for (const auto& q : test::contour(15.0, 1.0, true))
    p << "X" << q.x() * 1e3 << " Y" << q.y() * 1e3 << " C5\n";
  p << "M2\n";
  expect_same_as_whole(parsed(p.str()));
}

TEST(PlanInWindows, TangentJoinsWhereThetaChangesRateAsWhole) {
  // A stadium of lines and tangent half circles, three times round, C following the direction
  // of travel, then a line into a tangent arc with C at another rate: a θ window at every
  // tangent join, and no stop at any of them.
  std::ostringstream p;
  p << "G21 G90 G64 P0.02\nG0 X1150 Y-560 C0\nG1 F3000\n";
  for (int turn = 0; turn < 3; ++turn)
    p << "X1170 Y-560\nG3 X1170 Y-540 I0 J10 C" << 360 * turn + 180 << "\nG1 X1130 Y-540\n"
      << "G3 X1130 Y-560 I0 J-10 C" << 360 * (turn + 1) << "\nG1 X1150 Y-560\n";
  p << "X1170 Y-560 C1090\nG2 X1190 Y-580 I0 J-20 C1060\nM2\n";
  const Program program = parsed(p.str());
  expect_same_as_whole(program);
  const PlannedProgram whole = plan_program(program, kHome, {});
  ASSERT_TRUE(whole.ok());
  int at_rest = 0;  // ends of the contour's segments at rest
  for (const Segment& s : whole->segments)
    if (s.profile == Profile::path && std::abs(speed(s, s.law.rate_out)) < 1e-9) ++at_rest;
  EXPECT_EQ(at_rest, 1) << "at rest only at the contour's end";
}

TEST(PlanInWindows, ModesOffsetsArcsRapidsAndDwellsAsWhole) {
  const Program program = parsed(
      "G21 G90 G54\n"
      "G0 X1150 Y-550 C0\n"
      "G1 F900 X1160 Y-550\n"
      "X1165 Y-545 C10\n"
      "G2 X1170 Y-540 I0 J5\n"
      "G3 X1175 Y-535 R5 C20\n"
      "X1180 Y-530 R-6\n"
      "G61\n"
      "G1 X1185 Y-530\n"
      "X1185 Y-525 C30\n"
      "G64 P0.05\n"
      "X1190 Y-520\n"
      "X1195 Y-525\n"
      "G4 P0.2\n"
      "X1200 Y-520\n"
      "G92 X0 Y0 C0\n"
      "G1 X5 Y1\n"
      "G91 X2 Y2 C-5\n"
      "X2 Y-2\n"
      "X-1 Y3 C5\n"
      "G90 G92.1\n"
      "G0 X1150 Y-550\n"
      "M3 S8000\n"
      "G1 X1155 Y-551\n"
      "X1160 Y-549\n"
      "M5\n"
      "X1165 Y-551\n"
      "G55\n"
      "G1 X0 Y0\n"
      "X3 Y1\n"
      "G0 X0 Y0 C0\n"
      "M2\n");
  ProgramPlanning planning;
  planning.work_offsets.system[1] = {1.15, -0.55, 0.0};  // G55 about the home pose
  expect_same_as_whole(program, planning);
}

TEST(PlanInWindows, WithinTheDrivesLimitsAsPlanWithinLimits) {
  const MachineConfig config = default_config();
  ControlSettings control = config.control;
  ProgramPlanning planning;
  planning.path = config.path;
  const Program program = parsed(read(kPrograms / "cam-contour.ngc"));
  const LimitedPlan whole = plan_within_limits(program, kHome, planning, config.machine, control);
  ASSERT_TRUE(whole.planned.ok());
  ASSERT_TRUE(whole.verdict.ok) << whole.verdict.reason;
  for (const std::size_t w : {std::size_t{25}, std::size_t{300}}) {
    SCOPED_TRACE("window of " + std::to_string(w) + " blocks");
    const Windowed windowed =
        plan_windowed(program, planning, LimitCheck{config.machine, control, {}}, {w, 4});
    EXPECT_TRUE(windowed.verdict.ok) << windowed.verdict.reason;
    EXPECT_TRUE(same(windowed.segments, whole.planned->segments));
  }
}

TEST(PlanInWindows, HoldsABoundedNumberOfBlocksHoweverLongTheProgram) {
  // The same contour 20 times round: the window holds what one window needs, not the program.
  std::ostringstream p;
  p.precision(10);
  const auto points = test::contour(30.0, 0.2, false);
  p << "G21 G90\nG0 X" << points[0].x() * 1e3 << " Y" << points[0].y() * 1e3 << "\nG1 F1500\n";
  for (int round = 0; round < 20; ++round)
    for (std::size_t k = 1; k < points.size(); ++k)
      p << "X" << points[k].x() * 1e3 << " Y" << points[k].y() * 1e3 << "\n";
  p << "M2\n";
  const Program program = parsed(p.str());
  ASSERT_GT(program.blocks.size(), 18000u);
  const Windowed windowed = plan_windowed(program, {}, std::nullopt, {512, 16});
  EXPECT_GT(windowed.windows, 30u);
  EXPECT_LT(windowed.most_blocks, 2048u);
}

TEST(PlanInWindows, AFileReadLineByLineGivesTheBlocksOfTheParsedFile) {
  const std::filesystem::path file = kPrograms / "contour-pocket.ngc";
  const ParsedProgram whole = load_program(file);
  ASSERT_TRUE(whole.ok());
  ProgramResult<BlockSource> source = read_blocks(file);
  ASSERT_TRUE(source.ok());
  std::size_t k = 0;
  for (;;) {
    const ProgramResult<std::optional<Block>> block = source.value()();
    ASSERT_TRUE(block.ok()) << to_string(block.error());
    if (!*block) break;
    ASSERT_LT(k, whole->blocks.size());
    EXPECT_EQ((*block)->line, whole->blocks[k].line);
    EXPECT_EQ((*block)->column, whole->blocks[k].column);
    ++k;
  }
  EXPECT_EQ(k, whole->blocks.size());
}

TEST(PlanInWindows, AProgramCutShortIsRefusedAtItsEndLikeAParsedOne) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "archi-windowed-no-end.ngc";
  std::ofstream(file) << "G0 X1150 Y-550\nG1 F600 X1151\n";
  ProgramResult<BlockSource> source = read_blocks(file);
  ASSERT_TRUE(source.ok());
  WindowedPlanner planner(source.value(), kHome, {}, std::nullopt);
  const auto part = planner.next();
  ASSERT_FALSE(part.ok());
  EXPECT_EQ(part.error().line, 2);
  EXPECT_NE(part.error().message.find("no end"), std::string::npos) << part.error().message;
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace archi
