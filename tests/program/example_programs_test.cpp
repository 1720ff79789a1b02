// The example programs in resources/programs: each parses, plans from the home pose and
// keeps every sampled pose of every segment inside the workspace of the default machine.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/model/workspace.hpp"
#include "archi/program/plan_program.hpp"
#include "segment_geometry.hpp"

namespace archi {
namespace {

const std::filesystem::path kPrograms =
    std::filesystem::path(ARCHI_SOURCE_DIR) / "resources/programs";
const Pose kHome(1.15, -0.55, 0.0);  // docs/model.md: full turns around here stay inside
constexpr int kSamples = 400;

std::vector<std::filesystem::path> examples() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(kPrograms))
    if (entry.path().extension() == ".ngc") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

PlannedMotion plan_example(const std::string& name, const ProgramPlanning& options = {}) {
  const PlannedProgram planned = plan_program(load_program(kPrograms / name), kHome, options);
  EXPECT_TRUE(planned.ok()) << name << ": " << (planned.ok() ? "" : to_string(planned.error()));
  return planned.ok() ? planned.value() : PlannedMotion{};
}

TEST(ExamplePrograms, EachParsesPlansAndStaysInTheWorkspace) {
  const Machine machine =
      load_machine_config(std::filesystem::path(ARCHI_SOURCE_DIR) / "resources/archi.toml").machine;
  const auto files = examples();
  EXPECT_GE(files.size(), 3u);
  for (const auto& file : files) {
    SCOPED_TRACE(file.filename().string());
    const PlannedProgram planned = plan_program(load_program(file), kHome, {});
    ASSERT_TRUE(planned.ok()) << to_string(planned.error());
    const PlannedMotion& m = planned.value();
    EXPECT_FALSE(m.segments.empty());
    Pose at = kHome;
    int checked = 0;
    for (const Segment& s : m.segments) {
      EXPECT_EQ(s.start, at) << "line " << s.source_line;
      at = s.end;
      EXPECT_GT(s.duration, 0.0);
      EXPECT_GT(s.source_line, 0);
      for (const Pose& p : test::sample(s, kSamples)) {
        const WorkspaceCheck check = check_workspace(machine, p);
        ASSERT_TRUE(check.ok()) << "line " << s.source_line << " at (" << p.transpose()
                                << "): " << check.describe();
        ++checked;
      }
    }
    EXPECT_GT(checked, 0);
  }
}

TEST(ExamplePrograms, PaperMoveIsThePapersMoveIn400ms) {
  const PlannedMotion m = plan_example("paper-move.ngc");
  const Pose from(0.95, -0.5, kPi / 2), to(1.35, -0.65, 0.0);
  const auto move = std::find_if(m.segments.begin(), m.segments.end(), [&](const Segment& s) {
    return (s.start - from).norm() < 1e-12 && (s.end - to).norm() < 1e-12;
  });
  ASSERT_NE(move, m.segments.end()) << "no segment from x_i to x_f";
  EXPECT_EQ(move->kind, SegmentKind::line);
  EXPECT_EQ(move->profile, Profile::sine_ramp);
  EXPECT_NEAR(move->duration, 0.400, 1e-6);
  // The paper's 1.5 m/s on x: peak = 1.5 × average.
  EXPECT_NEAR(1.5 * (to.x() - from.x()) / move->duration, 1.5, 1e-5);
}

TEST(ExamplePrograms, ContourPocketStaysInItsBoxAndUsesEveryArcForm) {
  // The arcs as programmed: each one segment under exact stop.
  ProgramPlanning exact_stop;
  exact_stop.path.blend = false;
  int cw = 0, ccw = 0, full = 0;
  for (const Segment& s : plan_example("contour-pocket.ngc", exact_stop).segments) {
    if (s.kind == SegmentKind::arc) {
      (s.direction > 0 ? ccw : cw) += 1;
      if (s.start.head<2>() == s.end.head<2>()) ++full;
    }
  }
  // As it runs, blended (the configured default).
  const PlannedMotion m = plan_example("contour-pocket.ngc");
  for (const Segment& s : m.segments) {
    for (const Pose& p : test::sample(s, kSamples)) {
      EXPECT_GE(p.x(), 1.0 - 1e-12);
      EXPECT_LE(p.x(), 1.3 + 1e-12);
      EXPECT_GE(p.y(), -0.65 - 1e-12);
      EXPECT_LE(p.y(), -0.45 + 1e-12);
      EXPECT_NEAR(p.z(), 0.0, 1e-12);
    }
  }
  EXPECT_EQ(cw, 4);
  EXPECT_EQ(ccw, 2);
  EXPECT_EQ(full, 1);
  // The long arc by R-20: three quarters of a circle of 20 mm, as programmed (blended, its
  // corner with the line before it is cut).
  double long_arc = 0.0;
  for (const Segment& s : plan_example("contour-pocket.ngc", exact_stop).segments)
    if (s.source_line == 11) long_arc += test::sampled_length(s, 4000);
  EXPECT_NEAR(long_arc, 1.5 * kPi * 0.020, 1e-7);
  EXPECT_LT((m.end - Pose(1.15, -0.55, 0.0)).norm(), 1e-12);
}

TEST(ExamplePrograms, CamContourIsDenseClosedAndFitsTheCore) {
  // The chords as written: every G1 of the program, from the G0's end.
  const ParsedProgram parsed = load_program(kPrograms / "cam-contour.ngc");
  ASSERT_TRUE(parsed.ok());
  std::vector<Eigen::Vector2d> chords;
  for (const Block& b : parsed->blocks) {
    if (!b.moves() || !b.x_mm || !b.y_mm) continue;
    if (b.motion == Motion::linear && chords.empty()) ADD_FAILURE() << "no G0 before the chords";
    if (b.motion == Motion::rapid && !chords.empty()) break;
    chords.emplace_back(b.x_mm->value / 1e3, b.y_mm->value / 1e3);
  }
  ASSERT_GT(chords.size(), 1000u);
  double shortest = 1.0, longest = 0.0;
  for (std::size_t k = 1; k < chords.size(); ++k) {
    shortest = std::min(shortest, (chords[k] - chords[k - 1]).norm());
    longest = std::max(longest, (chords[k] - chords[k - 1]).norm());
  }
  EXPECT_GE(shortest, 0.05e-3);
  EXPECT_LE(longest, 0.2e-3 + 1e-9);
  EXPECT_LT((chords.back() - chords.front()).norm(), 1e-12) << "the contour is closed";
  // As it runs (blended, the configured default) and with exact stops.
  const PlannedMotion m = plan_example("cam-contour.ngc");
  EXPECT_LE(m.segments.size(), kProgramCapacity);
  EXPECT_LT((m.end - kHome).norm(), 1e-12);
  ProgramPlanning exact_stop;
  exact_stop.path.blend = false;
  const PlannedMotion stopped = plan_example("cam-contour.ngc", exact_stop);
  EXPECT_LT(m.duration(), stopped.duration());
  std::cout << "[measured] cam-contour.ngc: " << chords.size() - 1 << " chords of "
            << shortest * 1e3 << " to " << longest * 1e3 << " mm; " << m.segments.size()
            << " segments, " << m.duration() << " s blended (G64), " << stopped.duration()
            << " s with exact stops (G61), from the home pose\n";
}

TEST(ExamplePrograms, FullTurnTurnsAtAFixedPoint) {
  const PlannedMotion m = plan_example("full-turn.ngc");
  double lowest = 0.0, highest = 0.0;
  for (const Segment& s : m.segments) {
    EXPECT_EQ(s.kind, SegmentKind::line);
    EXPECT_LT((s.start.head<2>() - kHome.head<2>()).norm(), 1e-12);
    EXPECT_LT((s.end.head<2>() - kHome.head<2>()).norm(), 1e-12);
    lowest = std::min(lowest, s.end.z());
    highest = std::max(highest, s.end.z());
  }
  EXPECT_NEAR(highest, 2 * kPi, 1e-12);
  EXPECT_NEAR(lowest, -2 * kPi, 1e-12);
  EXPECT_NEAR(m.end.z(), 0.0, 1e-12);
  // One turn at 21600 °/min peak: 1.5 s; two turns: 3 s; one turn at rapid: 1.5 s; 2 dwells.
  EXPECT_NEAR(m.duration(), 1.5 + 1.0 + 3.0 + 1.0 + 1.5, 1e-9);
}

}  // namespace
}  // namespace archi
