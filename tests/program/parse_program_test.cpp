// Parsing of valid programs: every word, the modal state, the lexical forms operators write.
#include <gtest/gtest.h>

#include "archi/program/parse_program.hpp"

namespace archi {
namespace {

Program parse_ok(std::string_view text) {
  const ParsedProgram parsed = parse_program(text);
  EXPECT_TRUE(parsed.ok()) << (parsed.ok() ? "" : to_string(parsed.error()));
  return parsed.ok() ? parsed.value() : Program{};
}

TEST(ParseProgram, ReadsEveryWordOfALine) {
  const Program p = parse_ok(
      "N10 G1 X1.5 Y-2 C+90 F600\nN20 G3 X3 Y4 I-1.25 J.5\n"
      "N30 G2 X0 Y0 R-7.\nN40 G4 P0.25\nN50 M2\n");
  ASSERT_EQ(p.blocks.size(), 5u);
  const Block& b = p.blocks[0];
  EXPECT_EQ(b.line, 1);
  EXPECT_EQ(b.column, 1);
  EXPECT_EQ(b.number, 10);
  EXPECT_EQ(b.motion, Motion::linear);
  EXPECT_EQ(b.motion_column, 5);
  ASSERT_TRUE(b.x_mm && b.y_mm && b.c_deg);
  EXPECT_DOUBLE_EQ(b.x_mm->value, 1.5);
  EXPECT_EQ(b.x_mm->column, 8);
  EXPECT_DOUBLE_EQ(b.y_mm->value, -2.0);
  EXPECT_DOUBLE_EQ(b.c_deg->value, 90.0);
  EXPECT_EQ(b.feed_mm_per_min, 600.0);
  EXPECT_FALSE(b.i_mm || b.j_mm || b.r_mm || b.dwell_s);
  EXPECT_TRUE(b.moves());

  const Block& arc = p.blocks[1];
  EXPECT_EQ(arc.motion, Motion::arc_counterclockwise);
  EXPECT_DOUBLE_EQ(arc.i_mm->value, -1.25);
  EXPECT_DOUBLE_EQ(arc.j_mm->value, 0.5);
  EXPECT_FALSE(arc.c_deg);
  EXPECT_EQ(arc.feed_mm_per_min, 600.0) << "F is modal";

  EXPECT_EQ(p.blocks[2].motion, Motion::arc_clockwise);
  EXPECT_DOUBLE_EQ(p.blocks[2].r_mm->value, -7.0);

  const Block& dwell = p.blocks[3];
  ASSERT_TRUE(dwell.dwell_s);
  EXPECT_DOUBLE_EQ(dwell.dwell_s->value, 0.25);
  EXPECT_EQ(dwell.dwell_s->column, 8);
  EXPECT_FALSE(dwell.moves());

  EXPECT_TRUE(p.blocks[4].program_end);
  EXPECT_FALSE(p.blocks[3].program_end);
}

TEST(ParseProgram, CaseSpacesCommentsAndDelimiters) {
  const Program p = parse_ok(
      "%\r\n"
      "(a comment line)\r\n"
      "\r\n"
      "  g 01  x 12.5 (inline) y -3 f 1200 ; the rest is a comment G0 Z\r\n"
      "; only a comment\r\n"
      "m30\r\n"
      "%\r\n");
  ASSERT_EQ(p.blocks.size(), 2u);
  const Block& b = p.blocks[0];
  EXPECT_EQ(b.line, 4);
  EXPECT_EQ(b.column, 3);
  EXPECT_EQ(b.motion, Motion::linear);
  EXPECT_DOUBLE_EQ(b.x_mm->value, 12.5);
  EXPECT_DOUBLE_EQ(b.y_mm->value, -3.0);
  EXPECT_EQ(b.feed_mm_per_min, 1200.0);
  EXPECT_EQ(p.blocks[1].line, 6);
  EXPECT_TRUE(p.blocks[1].program_end);
}

TEST(ParseProgram, LeadingZerosAndNumberForms) {
  const Program p = parse_ok("G00 X.5 Y5. C-0.25\nG01 X+3 F100\nG02 X1 I1\nG03 X0 I-1\nM02\n");
  EXPECT_EQ(p.blocks[0].motion, Motion::rapid);
  EXPECT_DOUBLE_EQ(p.blocks[0].x_mm->value, 0.5);
  EXPECT_DOUBLE_EQ(p.blocks[0].y_mm->value, 5.0);
  EXPECT_DOUBLE_EQ(p.blocks[0].c_deg->value, -0.25);
  EXPECT_EQ(p.blocks[1].motion, Motion::linear);
  EXPECT_DOUBLE_EQ(p.blocks[1].x_mm->value, 3.0);
  EXPECT_EQ(p.blocks[2].motion, Motion::arc_clockwise);
  EXPECT_EQ(p.blocks[3].motion, Motion::arc_counterclockwise);
  EXPECT_TRUE(p.blocks[4].program_end);
}

TEST(ParseProgram, MotionModeIsModal) {
  const Program p = parse_ok("G1 X1 F100\nY2\nC30\nG0 X0\nX5\nM2\n");
  ASSERT_EQ(p.blocks.size(), 6u);
  EXPECT_EQ(p.blocks[1].motion, Motion::linear);
  EXPECT_EQ(p.blocks[1].motion_column, 0) << "inherited, not written";
  EXPECT_EQ(p.blocks[2].motion, Motion::linear);
  EXPECT_EQ(p.blocks[3].motion, Motion::rapid);
  EXPECT_EQ(p.blocks[4].motion, Motion::rapid);
  EXPECT_FALSE(p.blocks[1].x_mm) << "only the words present on the line";
}

TEST(ParseProgram, DistanceModeIsModal) {
  const Program p = parse_ok("G0 X1\nG91 X1\nY1\nG90 X0\nC1\nM2\n");
  EXPECT_EQ(p.blocks[0].distance, Distance::absolute);
  EXPECT_EQ(p.blocks[1].distance, Distance::incremental);
  EXPECT_EQ(p.blocks[2].distance, Distance::incremental);
  EXPECT_EQ(p.blocks[3].distance, Distance::absolute);
  EXPECT_EQ(p.blocks[4].distance, Distance::absolute);
}

TEST(ParseProgram, AcceptsThePreambleModes) {
  const Program p = parse_ok("G17 G21 G90 G94\nG0 X0\nM2\n");
  ASSERT_EQ(p.blocks.size(), 3u);
  EXPECT_FALSE(p.blocks[0].moves());
  EXPECT_FALSE(p.blocks[0].motion);
}

TEST(ParseProgram, AcceptsACamPrologueOfCancelledModes) {
  // G40 (cutter compensation off), G49 (tool length offset off), G80 (canned cycle off):
  // ARCHI has none of those modes, so cancelling them changes nothing.
  const Program p = parse_ok("G17 G21 G40 G49 G80 G90 G94\nG0 X0\nG40\nM2\n");
  ASSERT_EQ(p.blocks.size(), 4u);
  EXPECT_FALSE(p.blocks[0].moves());
  EXPECT_FALSE(p.blocks[0].motion);
  EXPECT_EQ(p.blocks[0].distance, Distance::absolute);
  EXPECT_FALSE(p.blocks[2].moves());
  EXPECT_EQ(p.blocks[2].motion, Motion::rapid) << "G40 leaves the motion mode alone";
}

TEST(ParseProgram, ModeOnlyLinesAndMotionWithoutAxes) {
  // G1 alone sets the mode (as LinuxCNC); F alone sets the feed.
  const Program p = parse_ok("F250\nG1\nX3\nM2\n");
  EXPECT_FALSE(p.blocks[1].moves());
  EXPECT_EQ(p.blocks[2].motion, Motion::linear);
  EXPECT_EQ(p.blocks[2].feed_mm_per_min, 250.0);
}

TEST(ParseProgram, MotionAndEndOnOneLine) {
  const Program p = parse_ok("G0 X5 M2\n");
  ASSERT_EQ(p.blocks.size(), 1u);
  EXPECT_TRUE(p.blocks[0].moves());
  EXPECT_TRUE(p.blocks[0].program_end);
}

TEST(ParseProgram, TextAfterTheEndIsOnlyAllowedAsComments) {
  const Program p = parse_ok("G0 X5\nM2\n\n(done)\n%\n; bye\n");
  EXPECT_EQ(p.blocks.size(), 2u);
}

TEST(ParseProgram, NoFinalNewlineAndLastLine) {
  const Program p = parse_ok("G0 X5\nM2");
  EXPECT_EQ(p.blocks[1].line, 2);
}

TEST(ParseProgram, LimitValuesAreAccepted) {
  const Program p = parse_ok("G0 X1000000 Y-1000000\nM2\n");
  EXPECT_DOUBLE_EQ(p.blocks[0].x_mm->value, 1.0e6);
  EXPECT_DOUBLE_EQ(p.blocks[0].y_mm->value, -1.0e6);
}

}  // namespace
}  // namespace archi
