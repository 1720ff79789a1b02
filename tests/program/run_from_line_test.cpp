// Running a program from a chosen line: the planned segments from that line on are those of
// the whole program from that line on (the whole program's plan is the reference), after one
// rapid approach, also with the earlier lines planned a few blocks at a time as a program of
// any length is; lines that cannot be chosen are refused with the line to choose instead.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "archi/program/plan_program.hpp"
#include "archi/program/program_source.hpp"
#include "archi/program/run_from_line.hpp"

namespace archi {
namespace {

const Pose kHome(1.15, -0.55, 0.0);

// Incremental moves before and after the chosen lines, a feed set early and inherited, a
// rotation, arcs by centre and by radius, a dwell and comments.
constexpr const char* kProgram =
    "%\n"                           // 1
    "(run-from-line test)\n"        // 2
    "G17 G21 G90\n"                 // 3
    "N10 G91 G0 X-20 Y10\n"         // 4: incremental from wherever it starts
    "N20 G1 X5 F3000\n"             // 5
    "N30 G90 G1 X1140 Y-540 C30\n"  // 6
    "N40 G91 Y-5\n"                 // 7: G1 and F3000 inherited, incremental
    "\n"                            // 8
    "(the arcs)\n"                  // 9
    "N50 G2 X10 Y0 I5 J0 F1200\n"   // 10: incremental end, centre from the start
    "N60 G90 G3 X1160 Y-545 R10\n"  // 11
    "N70 G4 P0.2\n"                 // 12
    "N80 G91 G1 X-10 Y-10 C-30\n"   // 13
    "N90 G3 X0 Y0 I0 J5\n"          // 14: a full circle from where line 13 ends
    "N100 G90 G0 X1150 Y-550\n"     // 15
    "N110 M2\n"                     // 16
    "(after the end)\n";            // 17

Program parse_ok(std::string_view text) {
  const ParsedProgram parsed = parse_program(text);
  EXPECT_TRUE(parsed.ok()) << (parsed.ok() ? "" : to_string(parsed.error()));
  return parsed.ok() ? parsed.value() : Program{};
}

/// Planned with exact stops (G61), so that the rest of a program compares segment for segment
/// with the whole program's: blended (G64), the first move after the approach starts from rest
/// where in the whole program it continued the previous one.
PlannedMotion plan_ok(const Program& program, const Pose& start) {
  ProgramPlanning exact_stop;
  exact_stop.path.blend = false;
  const PlannedProgram planned = plan_program(program, start, exact_stop);
  EXPECT_TRUE(planned.ok()) << (planned.ok() ? "" : to_string(planned.error()));
  return planned.ok() ? planned.value() : PlannedMotion{};
}

void expect_same_segment(const Segment& got, const Segment& want) {
  SCOPED_TRACE("line " + std::to_string(want.source_line));
  EXPECT_EQ(got.kind, want.kind);
  EXPECT_EQ(got.source_line, want.source_line);
  EXPECT_EQ(got.direction, want.direction);
  EXPECT_LT((got.start - want.start).norm(), 1e-12);
  EXPECT_LT((got.end - want.end).norm(), 1e-12);
  EXPECT_NEAR(got.duration, want.duration, 1e-12);
  if (want.kind == SegmentKind::arc) {
    EXPECT_LT((got.center - want.center).norm(), 1e-12);
  }
}

/// The earlier lines planned `part` blocks at a time (blocks_from_line), as for a program
/// read line by line; kEarlierLinesPart is more than any program here has, i.e. whole.
constexpr std::size_t kParts[] = {1, 2, 3, kEarlierLinesPart};

ProgramResult<ProgramFromLine> from_line_in_parts(const Program& whole, int line, const Pose& start,
                                                  const WorkOffsets& offsets, std::size_t part) {
  ProgramResult<BlocksFromLine> from =
      blocks_from_line(blocks_of(whole), line, start, offsets, part);
  if (!from) return from.error();
  ProgramResult<Program> blocks = all_blocks(from.value().blocks);
  if (!blocks) return blocks.error();
  return ProgramFromLine{std::move(blocks).value(), from->line_start};
}

/// From every line that moves or dwells, from two start poses: the approach, then exactly
/// the whole program's segments of that line and the later ones.
TEST(RunFromLine, PlansAsTheWholeProgramFromThatLineOn) {
  const Program whole = parse_ok(kProgram);
  for (const std::size_t part : kParts)
    for (const Pose& start : {kHome, Pose(1.10, -0.60, 0.5)}) {
      const PlannedMotion reference = plan_ok(whole, start);
      for (const int line : {4, 5, 6, 7, 10, 11, 12, 13, 14, 15}) {
        SCOPED_TRACE("from line " + std::to_string(line) + ", parts of " + std::to_string(part));
        const ProgramResult<ProgramFromLine> from =
            from_line_in_parts(whole, line, start, {}, part);
        ASSERT_TRUE(from.ok()) << to_string(from.error());
        const PlannedMotion planned = plan_ok(from->program, start);
        const auto first = std::find_if(reference.segments.begin(), reference.segments.end(),
                                        [&](const Segment& s) { return s.source_line >= line; });
        ASSERT_NE(first, reference.segments.end());
        const std::vector<Segment> rest(first, reference.segments.end());
        // Line 4 is the first that moves: the machine is already where it starts.
        const std::size_t approaches = (rest.front().start - start).norm() > 1e-9 ? 1 : 0;
        EXPECT_EQ(approaches, line == 4 ? 0u : 1u);
        ASSERT_EQ(planned.segments.size(), rest.size() + approaches);
        if (approaches == 1) {
          const Segment& approach = planned.segments.front();
          EXPECT_EQ(approach.kind, SegmentKind::line);
          EXPECT_EQ(approach.source_line, line) << "the approach is reported on the chosen line";
          EXPECT_LT((approach.start - start).norm(), 1e-12);
          EXPECT_LT((approach.end - rest.front().start).norm(), 1e-9);
        }
        EXPECT_LT((from->line_start - rest.front().start).norm(), 1e-9);
        for (std::size_t k = 0; k < rest.size(); ++k)
          expect_same_segment(planned.segments[k + approaches], rest[k]);
        EXPECT_LT((planned.end - reference.end).norm(), 1e-12);
      }
    }
}

/// Planned with exact stops in the work coordinates `offsets`.
PlannedMotion plan_ok(const Program& program, const Pose& start, const WorkOffsets& offsets) {
  ProgramPlanning exact_stop;
  exact_stop.path.blend = false;
  exact_stop.work_offsets = offsets;
  const PlannedProgram planned = plan_program(program, start, exact_stop);
  EXPECT_TRUE(planned.ok()) << (planned.ok() ? "" : to_string(planned.error()));
  return planned.ok() ? planned.value() : PlannedMotion{};
}

// Work systems and G92 shifts changed before the chosen lines: G55, a G92 on top of it, the
// shift cancelled, G54 again; the core's table has a G92 shift of its own.
constexpr const char* kOffsetProgram =
    "G21 G90 G61\n"            // 1
    "G55 G0 X5 Y5\n"           // 2: G55's zero is 1.10, -0.60
    "G1 X20 Y10 F3000\n"       // 3
    "G92 X0 Y0 C0\n"           // 4: here is 0, 0, 0
    "G1 X-10 Y5 C20\n"         // 5
    "G91 G1 X4 Y-3\n"          // 6
    "G90 G92.1\n"              // 7: the shift gone: back to G55's own
    "G1 X30 Y-5\n"             // 8
    "G54 G1 X1140 Y-560 C0\n"  // 9: G54's zero is the table's (0, 0, 0) + its G92
    "G1 X1150\n"               // 10
    "M2\n";                    // 11

TEST(RunFromLine, TheEarlierLinesWorkCoordinatesAreInForce) {
  WorkOffsets table;
  table.system[1] = {1.10, -0.60, 0.0};  // G55
  table.g92 = {0.002, -0.001, radians(1.0)};
  table.active = 1;
  const Program whole = parse_ok(kOffsetProgram);
  for (const std::size_t part : kParts)
    for (const Pose& start : {kHome, Pose(1.12, -0.57, 0.2)}) {
      const PlannedMotion reference = plan_ok(whole, start, table);
      for (const int line : {3, 5, 6, 8, 9, 10}) {
        SCOPED_TRACE("from line " + std::to_string(line) + ", parts of " + std::to_string(part));
        const ProgramResult<ProgramFromLine> from =
            from_line_in_parts(whole, line, start, table, part);
        ASSERT_TRUE(from.ok()) << to_string(from.error());
        const PlannedMotion planned = plan_ok(from->program, start, table);
        const auto first = std::find_if(reference.segments.begin(), reference.segments.end(),
                                        [&](const Segment& s) { return s.source_line >= line; });
        ASSERT_NE(first, reference.segments.end());
        const std::vector<Segment> rest(first, reference.segments.end());
        EXPECT_LT((from->line_start - rest.front().start).norm(), 1e-9);
        ASSERT_EQ(planned.segments.size(), rest.size() + 1);
        EXPECT_LT((planned.segments.front().start - start).norm(), 1e-12);
        EXPECT_LT((planned.segments.front().end - rest.front().start).norm(), 1e-9);
        for (std::size_t k = 0; k < rest.size(); ++k)
          expect_same_segment(planned.segments[k + 1], rest[k]);
        EXPECT_LT((planned.end - reference.end).norm(), 1e-9);
        EXPECT_EQ(planned.work_offsets.active, reference.work_offsets.active);
        EXPECT_LT((planned.work_offsets.shift() - reference.work_offsets.shift()).norm(), 1e-12);
      }
    }
}

TEST(RunFromLine, TheApproachIsARapid) {
  const Program whole = parse_ok(kProgram);
  const ProgramResult<ProgramFromLine> from = program_from_line(whole, 10, kHome, {});
  ASSERT_TRUE(from.ok()) << to_string(from.error());
  ASSERT_EQ(from->program.blocks.size(), 9u) << "mode, approach, lines 10..16";
  const Block& mode = from->program.blocks[0];
  EXPECT_FALSE(mode.moves());
  EXPECT_EQ(mode.shift, WorkShift::none) << "no G92 before line 10";
  const Block& approach = from->program.blocks[1];
  EXPECT_EQ(approach.motion, Motion::rapid);
  EXPECT_EQ(approach.distance, Distance::absolute);
  // Line 10 starts where line 7 ended: X1140 Y-545, θ 30°.
  EXPECT_NEAR(approach.x_mm->value, 1140.0, 1e-9);
  EXPECT_NEAR(approach.y_mm->value, -545.0, 1e-9);
  EXPECT_NEAR(approach.c_deg->value, 30.0, 1e-9);
  const PlannedMotion planned = plan_ok(from->program, kHome);
  const Segment& s = planned.segments.front();
  const ProgramPlanning rapid;
  const double xy = (s.end.head<2>() - s.start.head<2>()).norm() / rapid.rapid_speed;
  const double turn = std::abs(s.end.z() - s.start.z()) / rapid.rapid_turn_rate;
  EXPECT_NEAR(s.duration, 1.5 * std::max(xy, turn), 1e-12);
  EXPECT_EQ(from->program.blocks[2].line, 10);
  EXPECT_EQ(from->program.blocks[2].feed_mm_per_min, 1200.0);
}

TEST(RunFromLine, NoApproachWhenTheMachineIsAtTheLinesStart) {
  const Program whole = parse_ok(kProgram);
  const Pose at_line_10(1.140, -0.545, radians(30.0));
  const ProgramResult<ProgramFromLine> from = program_from_line(whole, 10, at_line_10, {});
  ASSERT_TRUE(from.ok()) << to_string(from.error());
  const PlannedMotion planned = plan_ok(from->program, at_line_10);
  ASSERT_FALSE(planned.segments.empty());
  EXPECT_EQ(planned.segments.front().kind, SegmentKind::arc);
}

std::string refusal(const Program& program, int line) {
  const ProgramResult<ProgramFromLine> from = program_from_line(program, line, kHome, {});
  EXPECT_FALSE(from.ok()) << "line " << line << " accepted";
  if (from.ok()) return {};
  EXPECT_EQ(from.error().line, line);
  return from.error().message;
}

TEST(RunFromLine, RefusesLinesThatCannotBeChosen) {
  const Program whole = parse_ok(kProgram);
  EXPECT_NE(refusal(whole, 0).find("numbered from 1"), std::string::npos) << refusal(whole, 0);
  EXPECT_NE(refusal(whole, -3).find("first block is on line 3"), std::string::npos);
  // A comment, a blank line: the refusal names the next line that moves.
  EXPECT_NE(refusal(whole, 9).find("next line that moves is line 10"), std::string::npos)
      << refusal(whole, 9);
  EXPECT_NE(refusal(whole, 8).find("next line that moves is line 10"), std::string::npos);
  EXPECT_NE(refusal(whole, 2).find("next line that moves is line 4"), std::string::npos);
  EXPECT_NE(refusal(whole, 16).find("program's end"), std::string::npos) << refusal(whole, 16);
  EXPECT_NE(refusal(whole, 17).find("after the program's end (M2/M30 on line 16)"),
            std::string::npos)
      << refusal(whole, 17);
  EXPECT_NE(refusal(whole, 500).find("after the program's end"), std::string::npos);
  EXPECT_NE(refusal(whole, 16).find("cannot run the program from this line"), std::string::npos);
}

// A long program, read one block at a time: blocks_from_line reads it only up to the chosen
// line, and the rest as it is asked for, the earlier lines planned in parts.
TEST(RunFromLine, AProgramReadBlockByBlockIsReadOnlyUpToTheChosenLine) {
  const int kLines = 20000, kChosen = 15001;
  const Program zig_zag = parse_ok("G1 X1150.1 Y-550 F3000\nG1 X1150 Y-549.9\nM2\n");
  int read = 0;
  BlockSource source = [&]() -> ProgramResult<std::optional<Block>> {
    if (read == kLines) return std::optional<Block>{};
    Block b = zig_zag.blocks[read % 2];  // chords of 0.1 and 0.14 mm, one a line
    b.line = ++read;
    return std::optional<Block>{b};
  };
  ProgramResult<BlocksFromLine> from = blocks_from_line(source, kChosen, kHome, {}, 1000);
  ASSERT_TRUE(from.ok()) << to_string(from.error());
  EXPECT_EQ(read, kChosen) << "read beyond the chosen line before it was asked for";
  EXPECT_LT((from->line_start - Pose(1.1500, -0.5499, 0.0)).norm(), 1e-12)
      << "line 15000 (even) ends at X1150 Y-549.9";
  const ProgramResult<Program> rest = all_blocks(from.value().blocks);
  ASSERT_TRUE(rest.ok()) << to_string(rest.error());
  EXPECT_EQ(read, kLines);
  ASSERT_EQ(rest->blocks.size(), std::size_t(kLines - kChosen + 1 + 2)) << "mode, approach, rest";
  EXPECT_EQ(rest->blocks[2].line, kChosen);
  EXPECT_EQ(rest->blocks.back().line, kLines);
}

TEST(RunFromLine, AnEarlierLineThatDoesNotPlanIsReportedOnItsLine) {
  // Line 2's arc has radii 5 and 8 mm: the whole program does not plan, nor any part after it.
  const Program p = parse_ok("G0 X1150 Y-550\nG2 X1160 Y-547 I5 J0 F600\nG1 X1140\nM2\n");
  for (const std::size_t part : kParts) {
    const ProgramResult<ProgramFromLine> from = from_line_in_parts(p, 3, kHome, {}, part);
    ASSERT_FALSE(from.ok());
    EXPECT_EQ(from.error().line, 2);
    EXPECT_NE(from.error().message.find("radius"), std::string::npos) << from.error().message;
  }
}

TEST(RunFromLine, AModeOnlyLineIsAStart) {
  const Program whole = parse_ok(kProgram);
  const ProgramResult<ProgramFromLine> from =
      program_from_line(whole, 3, kHome, {});  // G17 G21 G90
  ASSERT_TRUE(from.ok()) << to_string(from.error());
  const PlannedMotion planned = plan_ok(from->program, kHome);
  const PlannedMotion reference = plan_ok(whole, kHome);
  EXPECT_EQ(planned.segments.size(), reference.segments.size()) << "no approach: at the start";
}

}  // namespace
}  // namespace archi
