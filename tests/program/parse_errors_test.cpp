// Every class of error a program can have, with the line and column it names and the words
// that tell the operator what to write instead. Errors found while planning (they depend on
// where the nacelle starts) are in plan_program_test.cpp.
#include <gtest/gtest.h>

#include <string>

#include "archi/program/parse_program.hpp"

namespace archi {
namespace {

struct Case {
  const char* what;
  std::string program;
  int line;
  int column;
  const char* says;  ///< part of the message
};

void expect_error(const Case& c) {
  SCOPED_TRACE(c.what);
  const ParsedProgram parsed = parse_program(c.program);
  ASSERT_FALSE(parsed.ok()) << "accepted:\n" << c.program;
  const ProgramError& e = parsed.error();
  EXPECT_EQ(e.line, c.line) << e.message;
  EXPECT_EQ(e.column, c.column) << e.message;
  EXPECT_NE(e.message.find(c.says), std::string::npos)
      << "message: " << e.message << "\nexpected to contain: " << c.says;
}

TEST(ParseErrors, Lexical) {
  const Case cases[] = {
      {"unknown letter Z", "G0 X1\nG0 Z5\nM2\n", 2, 4, "parallel part has no Z"},
      {"rotary axis named A", "G0 A90\nM2\n", 1, 4, "write C instead of A"},
      {"unknown letter Q", "G0 X1 Q3\nM2\n", 1, 7, "unknown word 'Q'"},
      {"exponent", "G0 X1e3\nM2\n", 1, 6, "write 1000, not 1e3"},
      {"K in the XY plane", "G2 X1 I1 K0\nM2\n", 1, 10, "I and J only"},
      {"negative spindle speed", "S-1000\nM2\n", 1, 1, "cannot be negative"},
      {"missing number", "G0 X\nM2\n", 1, 4, "X needs a number after it"},
      {"sign without digits", "G0 Y- 5\nM2\n", 1, 4, "Y needs a number after it"},
      {"NaN is not a number", "G0 XNAN\nM2\n", 1, 4, "X needs a number after it"},
      {"two decimal points", "G0 X1.2.3\nM2\n", 1, 4, "X1.2.3 is not a number"},
      {"decimal comma", "G0 X1,5\nM2\n", 1, 4, "one decimal point"},
      {"number without a letter", "G0 X1 2\nM2\n", 1, 7, "number without a letter"},
      {"absurd value", "G0 X2000000\nM2\n", 1, 4, "within ±1000000"},
      {"overflowing value", "G0 Y" + std::string(400, '9') + "\nM2\n", 1, 4, "out of range"},
      {"exponent in a feed", "G1 X1 F1e7\nM2\n", 1, 9, "exponent"},
      {"absurd feed", "G1 X1 F2000000\nM2\n", 1, 7, "within ±1000000"},
      {"parameters", "G0 X#1\nM2\n", 1, 4, "X needs a number"},
      {"expression", "#1=5\nM2\n", 1, 1, "parameters and expressions are not supported"},
      {"block delete", "/G0 X1\nM2\n", 1, 1, "block delete"},
      {"unclosed comment", "G0 X1 (to the left\nM2\n", 1, 7, "comment not closed"},
      {"closing parenthesis alone", "G0 X1 )\nM2\n", 1, 7, "')' without '('"},
      {"percent with words", "% G0 X1\nM2\n", 1, 1, "must be alone on its line"},
      {"columns count characters, not bytes", "(θ = 90°) G0 Z1\nM2\n", 1, 14, "has no Z"},
      {"stray character", "G0 X1 @\nM2\n", 1, 7, "unexpected character '@'"},
      {"stray non-ASCII character", "G0 X1 µ\nM2\n", 1, 7, "unexpected character 'µ'"},
  };
  for (const Case& c : cases) expect_error(c);
}

TEST(ParseErrors, Codes) {
  const Case cases[] = {
      {"unknown G code", "G0 X1\nG5 X2\nM2\n", 2, 1, "unknown G code G5"},
      {"decimal G code", "G91.1 X2\nM2\n", 1, 1, "unknown G code G91.1"},
      {"inches", "G20\nG0 X1\nM2\n", 1, 1, "write the program in millimetres"},
      {"other planes", "G18\nG0 X1\nM2\n", 1, 1, "XY plane only"},
      {"inverse time feed", "G93 G1 X1 F2\nM2\n", 1, 1, "G94"},
      {"unknown M code", "G0 X1\nM48\nM2\n", 2, 1, "unknown M code M48"},
      {"spindle on without a speed", "M3\nG0 X1\nM2\n", 1, 1, "needs a spindle speed"},
      {"two motion codes", "G0 G1 X1 F5\nM2\n", 1, 4, "G0 and G1 on one line"},
      {"two distance modes", "G90 G0 G91 X1\nM2\n", 1, 8, "one distance mode"},
      {"two ends", "G0 X1\nM2 M30\n", 2, 4, "ends once"},
      {"duplicate word", "G0 X1 Y2 X3\nM2\n", 1, 10, "X appears twice"},
      {"duplicate feed", "G1 X1 F5 F6\nM2\n", 1, 10, "F appears twice"},
      {"N not first", "G0 N10 X1\nM2\n", 1, 4, "first word"},
      {"N not whole", "N1.5 G0 X1\nM2\n", 1, 1, "whole number"},
  };
  for (const Case& c : cases) expect_error(c);
}

TEST(ParseErrors, MissingOrMisplacedParameters) {
  const Case cases[] = {
      {"axis before any motion mode", "X10\nM2\n", 1, 1, "no motion mode yet"},
      {"G1 without any F", "G0 X0\nG1 X10\nM2\n", 2, 1, "G1 needs a feed"},
      {"inherited G1 without F", "G1\nX10 Y2\nM2\n", 2, 1, "G1 needs a feed"},
      {"G2 without F", "G2 X10 I5\nM2\n", 1, 1, "G2 needs a feed"},
      {"G2 without I, J or R", "G1 X0 F100\nG2 X10 Y0\nM2\n", 2, 1, "I and J"},
      {"inherited G3 without I, J or R", "G3 X10 I5 F9\nX0\nM2\n", 2, 1, "G3 needs its centre"},
      {"arc without end point", "G2 I5 F100\nM2\n", 1, 1, "needs its end point"},
      {"arc with I J and R", "G2 X1 I1 R1 F5\nM2\n", 1, 10, "not both"},
      {"arc centre on its start", "G2 X1 I0 J0 F5\nM2\n", 1, 7, "no radius"},
      {"arc of zero radius", "G3 X1 R0 F5\nM2\n", 1, 7, "needs a radius"},
      {"I on a straight move", "G1 X1 I1 F5\nM2\n", 1, 7, "I belongs to an arc"},
      {"R with rapid mode inherited", "G0 X0\nX1 R3\nM2\n", 2, 4, "motion here is G0"},
      {"F of zero", "G1 X1 F0\nM2\n", 1, 7, "above 0"},
      {"negative F", "G1 X1 F-5\nM2\n", 1, 7, "above 0"},
      {"dwell without time", "G4\nG0 X1\nM2\n", 1, 1, "G4 P0.5"},
      {"negative dwell", "G4 P-1\nG0 X1\nM2\n", 1, 4, "cannot be negative"},
      {"P without G4", "G0 X1 P2\nM2\n", 1, 7, "needs one of them on its line"},
      {"dwell with a move", "G4 P1 X5\nM2\n", 1, 7, "G4 takes only P"},
      {"dwell with a motion code", "G1 G4 P1 F5\nM2\n", 1, 1, "put the dwell on its own line"},
  };
  for (const Case& c : cases) expect_error(c);
}

TEST(ParseErrors, ProgramAsAWhole) {
  const Case cases[] = {
      {"words after M2", "G0 X1\nM2\n\nG0 X2\n", 4, 1,
       "nothing may follow the program end (line 2)"},
      {"words after M30 on the same line as a comment", "G0 X1\nM30\n(ok) G4 P1\n", 3, 6,
       "nothing may follow"},
      {"empty program", "", 1, 1, "the program is empty"},
      {"comments only", "%\n(nothing)\n%\n", 1, 1, "the program is empty"},
      {"no motion", "G21 G90\nG4 P1\nM2\n", 3, 1, "moves nothing"},
      {"motion mode but no axis", "G1 F100\nM2\n", 2, 1, "moves nothing"},
      {"no end", "G0 X1\nG0 Y1\n", 2, 1, "no end: add M2"},
  };
  for (const Case& c : cases) expect_error(c);
}

TEST(ParseErrors, ErrorToString) {
  EXPECT_EQ(to_string(ProgramError{3, 7, "bad"}), "line 3, column 7: bad");
  EXPECT_EQ(to_string(ProgramError{0, 0, "no file"}), "no file");
}

}  // namespace
}  // namespace archi
