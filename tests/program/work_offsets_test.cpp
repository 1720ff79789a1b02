// Work coordinates (G54..G59, G92, G92.1) and the words CAM post-processors emit (T, M6, M3,
// M7, S, Z): what the parser accepts and refuses, and that an offset shifts every planned
// segment by exactly the offset. The reference is the same program shifted by hand and
// planned without offsets, never the planner's own arithmetic.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "archi/program/plan_program.hpp"

namespace archi {
namespace {

constexpr double kRounding = 1e-12;  // m, rad: what only floating-point rounding separates

Program parse_ok(std::string_view text) {
  const ParsedProgram parsed = parse_program(text);
  EXPECT_TRUE(parsed.ok()) << (parsed.ok() ? "" : to_string(parsed.error())) << "\n" << text;
  return parsed.ok() ? parsed.value() : Program{};
}

void expect_refused(std::string_view text, int line, int column, std::string_view says) {
  SCOPED_TRACE(std::string(text));
  const ParsedProgram parsed = parse_program(text);
  ASSERT_FALSE(parsed.ok()) << "accepted";
  EXPECT_EQ(parsed.error().line, line) << parsed.error().message;
  EXPECT_EQ(parsed.error().column, column) << parsed.error().message;
  EXPECT_NE(parsed.error().message.find(says), std::string::npos) << parsed.error().message;
}

/// Planned with exact stops (G61): one segment per move, so that the segments compare one by
/// one (the offsets move the path; how it is blended is continuous_path_test.cpp's matter).
PlannedMotion plan_ok(std::string_view text, const Pose& start, const WorkOffsets& offsets) {
  ProgramPlanning options;
  options.path.blend = false;
  options.work_offsets = offsets;
  const PlannedProgram planned = plan_program(parse_program(text), start, options);
  EXPECT_TRUE(planned.ok()) << (planned.ok() ? "" : to_string(planned.error())) << "\n" << text;
  return planned.ok() ? planned.value() : PlannedMotion{};
}

void expect_same_motion(const PlannedMotion& actual, const PlannedMotion& expected) {
  ASSERT_EQ(actual.segments.size(), expected.segments.size());
  for (std::size_t i = 0; i < actual.segments.size(); ++i) {
    SCOPED_TRACE("segment " + std::to_string(i));
    const Segment& a = actual.segments[i];
    const Segment& e = expected.segments[i];
    EXPECT_EQ(a.kind, e.kind);
    EXPECT_EQ(a.source_line, e.source_line);
    EXPECT_NEAR((a.start - e.start).cwiseAbs().maxCoeff(), 0.0, kRounding);
    EXPECT_NEAR((a.end - e.end).cwiseAbs().maxCoeff(), 0.0, kRounding);
    EXPECT_NEAR((a.center - e.center).cwiseAbs().maxCoeff(), 0.0, kRounding);
    EXPECT_EQ(a.direction, e.direction);
    EXPECT_NEAR(a.duration, e.duration, 1e-9);
  }
}

WorkOffsets table_with(int active, const Vec3& offset) {
  WorkOffsets t;
  t.active = active;
  t.system[static_cast<std::size_t>(active - 1)] = offset;
  return t;
}

TEST(WorkOffsetParse, G54ToG59SelectASystemOnTheirLine) {
  const Program p = parse_ok("G54 G0 X1\nG55\nG56 G1 X2 F100\nG57\nG58\nG59 X3\nX4\nM2\n");
  ASSERT_EQ(p.blocks.size(), 8u);
  for (int k = 0; k < 6; ++k) {
    const Block& b = p.blocks[static_cast<std::size_t>(k)];
    ASSERT_TRUE(b.work_system) << "line " << b.line;
    EXPECT_EQ(*b.work_system, k + 1);
  }
  EXPECT_FALSE(p.blocks[6].work_system) << "the selection is modal in the plan, not repeated";
  EXPECT_TRUE(p.blocks[0].moves());
  EXPECT_FALSE(p.blocks[1].moves());
}

TEST(WorkOffsetParse, G92SetsAndG921CancelsWithoutMoving) {
  const Program p = parse_ok("G1 X10 F600\nG92 X0 Y0\nG92.1\nG0 X5\nM2\n");
  const Block& set = p.blocks[1];
  EXPECT_EQ(set.shift, WorkShift::set);
  ASSERT_TRUE(set.x_mm && set.y_mm);
  EXPECT_FALSE(set.c_deg);
  EXPECT_FALSE(set.moves()) << "G92 with the modal G1 in force moves nothing";
  EXPECT_EQ(p.blocks[2].shift, WorkShift::cancel);
  EXPECT_FALSE(p.blocks[2].moves());
}

TEST(WorkOffsetParse, RefusedWithLineColumnAndWhatToDo) {
  expect_refused("G0 X1\nG54 G55 X2\nM2\n", 2, 5, "one work coordinate system");
  expect_refused("G0 X1\nG92 G0 X0\nM2\n", 2, 5, "put the move on its own line");
  expect_refused("G0 X1\nG92\nM2\n", 2, 1, "G92 X0 Y0");
  expect_refused("G0 X1\nG92.1 X0\nM2\n", 2, 7, "takes no X, Y or C");
  expect_refused("G0 X1\nG92 X0 I2\nM2\n", 2, 8, "only X, Y and C");
  expect_refused("G0 X1\nG4 P1 G92 X0\nM2\n", 2, 1, "dwell on its own line");
  expect_refused("G10 L2 P1 X0\nG0 X1\nM2\n", 1, 5, "archi-ctl offset");
  expect_refused("G10 P1 X0\nG0 X1\nM2\n", 1, 1, "archi-ctl offset");
  expect_refused("G59.1\nG0 X1\nM2\n", 1, 1, "unknown G code G59.1");
}

TEST(MachiningWords, ToolChangeBeforeTheFirstMoveIsTheToolFitted) {
  const Program p = parse_ok("T1 M6\nG0 X1\nM2\n");
  EXPECT_EQ(p.blocks.size(), 3u);
  parse_ok("G21 G90\nT3\nM6\nT3 M6 G0 X1\nM2\n");  // on the first move's own line too
}

TEST(MachiningWords, ToolChangeAfterAMoveIsRefused) {
  expect_refused("T1 M6\nG0 X1\nT2 M6\nG0 X2\nM2\n", 3, 1, "no tool changer");
  expect_refused("G0 X1\nM6\nM2\n", 2, 1, "one program per tool");
  expect_refused("T1.5 M6\nG0 X1\nM2\n", 1, 1, "whole number");
  expect_refused("T1 T2\nG0 X1\nM2\n", 1, 4, "T appears twice");
}

TEST(MachiningWords, M3WithSTurnsTheSpindleOnForTheFollowingSegmentsAndM5Off) {
  const Program p = parse_ok("G0 X1\nS12000\nM3\nG1 X2 F600\nG4 P1\nM5 G1 X3\nM3 S8000 X4\nM2\n");
  EXPECT_EQ(p.blocks[0].spindle, Spindle::off);
  EXPECT_EQ(p.blocks[1].spindle, Spindle::off) << "S alone sets the speed, not the spindle";
  EXPECT_EQ(p.blocks[2].spindle, Spindle::clockwise);
  EXPECT_EQ(p.blocks[2].spindle_rpm, 12000.0);
  EXPECT_EQ(p.blocks[3].spindle, Spindle::clockwise) << "modal";
  EXPECT_EQ(p.blocks[5].spindle, Spindle::off);
  EXPECT_EQ(p.blocks[6].spindle_rpm, 8000.0);

  ProgramPlanning options;
  options.path.blend = false;  // one segment per move
  const PlannedProgram planned = plan_program(p, Pose::Zero(), options);
  ASSERT_TRUE(planned.ok()) << to_string(planned.error());
  const std::vector<Segment>& s = planned.value().segments;
  ASSERT_EQ(s.size(), 5u);  // G0, G1, the dwell, G1, G1
  const Spindle expected[] = {Spindle::off, Spindle::clockwise, Spindle::clockwise, Spindle::off,
                              Spindle::clockwise};
  const double rpm[] = {0.0, 12000.0, 12000.0, 12000.0, 8000.0};
  for (std::size_t k = 0; k < s.size(); ++k) {
    SCOPED_TRACE("segment " + std::to_string(k) + ", line " + std::to_string(s[k].source_line));
    EXPECT_EQ(s[k].spindle, expected[k]);
    EXPECT_EQ(s[k].spindle_rpm, rpm[k]);
  }
}

TEST(MachiningWords, SpindleWordsRefusedWithWhatToDo) {
  expect_refused("G0 X1\nM3\nM2\n", 2, 1, "M3 needs a spindle speed");
  expect_refused("G0 X1\nM4 S1000\nM2\n", 2, 1, "turns one way only");
  expect_refused("G0 X1\nM3 M5 S1\nM2\n", 2, 4, "M3 and M5 on one line");
  expect_refused("G0 X1\nS-5\nM2\n", 2, 1, "cannot be negative");
  expect_refused("G0 X1\nS1 S2\nM2\n", 2, 4, "S appears twice");
}

TEST(MachiningWords, CoolantAndZAreRefused) {
  expect_refused("G0 X1\nM7\nM2\n", 2, 1, "no coolant output");
  expect_refused("G0 X1\nM8\nM2\n", 2, 1, "no coolant output");
  expect_refused("G0 X1\nG0 X2 M9\nM2\n", 2, 7, "no coolant output");
  expect_refused("G0 X1\nG1 X2 Z-1 F100\nM2\n", 2, 7,
                 "ARCHI's parallel part has no Z; remove the Z words or post-process the program "
                 "for a 2D machine");
}

// A program with every kind of segment (rapid, line, arcs by I J and by R, a turn, a dwell,
// incremental moves), written in work coordinates.
constexpr std::string_view kProgram =
    "G0 X10 Y-20 C0\nG1 X30 F900\nG2 X40 Y-10 I0 J10\nG3 X30 Y0 R10\nG1 C45\nG4 P0.2\n"
    "G91 G1 X-5 Y-5\nG90 G0 X0 Y0\nM2\n";

// The same in machine coordinates for an offset of (200 mm, -300 mm, 30°).
constexpr std::string_view kProgramShifted =
    "G0 X210 Y-320 C30\nG1 X230 F900\nG2 X240 Y-310 I0 J10\nG3 X230 Y-300 R10\nG1 C75\n"
    "G4 P0.2\nG91 G1 X-5 Y-5\nG90 G0 X200 Y-300\nM2\n";

const Vec3 kOffset{0.2, -0.3, radians(30.0)};

TEST(WorkOffsetPlan, TheActiveSystemShiftsEverySegmentByItsOffset) {
  const Pose start(0.15, -0.25, radians(10.0));
  for (int system = 1; system <= kWorkSystems; ++system) {
    SCOPED_TRACE(work_system_name(system));
    const PlannedMotion shifted = plan_ok(kProgram, start, table_with(system, kOffset));
    const PlannedMotion reference = plan_ok(kProgramShifted, start, WorkOffsets{});
    expect_same_motion(shifted, reference);
  }
}

TEST(WorkOffsetPlan, G92OfTheCoreAddsToTheActiveSystem) {
  WorkOffsets table = table_with(2, Vec3{0.1, -0.2, radians(10.0)});
  table.g92 = Vec3{0.1, -0.1, radians(20.0)};
  const Pose start(0.15, -0.25, 0.0);
  expect_same_motion(plan_ok(kProgram, start, table),
                     plan_ok(kProgramShifted, start, WorkOffsets{}));
}

TEST(WorkOffsetPlan, AProgramsG5xSelectsFromTheCoresTable) {
  WorkOffsets table;          // G54 active, at zero
  table.system[2] = kOffset;  // G56
  const Pose start(0.15, -0.25, 0.0);
  // Selecting G56 moves nothing: the planned motion is the hand-shifted program's.
  expect_same_motion(
      plan_ok("G56\n" + std::string(kProgram), start, table),
      plan_ok("(G56 is in the table)\n" + std::string(kProgramShifted), start, WorkOffsets{}));
}

TEST(WorkOffsetPlan, G92MakesTheCurrentPointTheGivenCoordinates) {
  // From machine (150, -250) mm: G92 X0 Y0 makes it program (0, 0), so X10 Y-20 is machine
  // (160, -270), and G92.1 goes back to the core's system (here G54 at zero).
  const Pose start(0.15, -0.25, 0.0);
  const PlannedMotion motion =
      plan_ok("G92 X0 Y0\nG1 X10 Y-20 F600\nG92.1\nG0 X100 Y-100\nM2\n", start, WorkOffsets{});
  const PlannedMotion reference =
      plan_ok("G1 X160 Y-270 F600\nG0 X100 Y-100\nM2\n", start, WorkOffsets{});
  ASSERT_EQ(motion.segments.size(), 2u);
  EXPECT_EQ(motion.segments[0].source_line, 2);
  EXPECT_NEAR((motion.segments[0].end - reference.segments[0].end).norm(), 0.0, kRounding);
  EXPECT_NEAR((motion.segments[1].end - reference.segments[1].end).norm(), 0.0, kRounding);
}

TEST(WorkOffsetPlan, G92KeepsTheAxesItDoesNotName) {
  const Pose start(0.15, -0.25, radians(90.0));
  const PlannedMotion motion =
      plan_ok("G92 X0\nG0 X10 Y-200 C90\nM2\n", start, table_with(1, Vec3{0.0, 0.05, 0.0}));
  ASSERT_EQ(motion.segments.size(), 1u);
  const Pose expected(0.16, -0.15, radians(90.0));
  EXPECT_NEAR((motion.segments[0].end - expected).norm(), 0.0, kRounding);
}

TEST(WorkOffsetPlan, AnActiveSystemAtZeroPlansExactlyAsWithoutOffsets) {
  WorkOffsets table;  // G54 active at zero; the others are set but not in force
  for (int k = 1; k < kWorkSystems; ++k) table.system[static_cast<std::size_t>(k)] = kOffset;
  const Pose start(0.15, -0.25, radians(10.0));
  const PlannedMotion a = plan_ok(kProgramShifted, start, table);
  ProgramPlanning exact_stop;
  exact_stop.path.blend = false;
  const PlannedProgram b = plan_program(parse_program(kProgramShifted), start, exact_stop);
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(a.segments.size(), b.value().segments.size());
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    EXPECT_EQ(a.segments[i].start, b.value().segments[i].start) << "bit for bit";
    EXPECT_EQ(a.segments[i].end, b.value().segments[i].end);
  }
}

TEST(WorkOffsetPlan, InvalidTableIsAnOptionError) {
  ProgramPlanning options;
  options.work_offsets.active = 7;
  const PlannedProgram planned = plan_program(parse_program("G0 X1\nM2\n"), Pose::Zero(), options);
  ASSERT_FALSE(planned.ok());
  EXPECT_EQ(planned.error().line, 0);
  EXPECT_NE(planned.error().message.find("1..6"), std::string::npos);
}

}  // namespace
}  // namespace archi
