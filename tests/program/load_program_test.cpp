// Reading program files: a missing or unusable file is an error on line 0 that names it. A
// program's text read line by line (blocks_from_text) gives what parse_program gives.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "archi/program/parse_program.hpp"
#include "archi/program/program_source.hpp"

namespace archi {
namespace {

std::filesystem::path scratch(const char* name) {
  const auto dir = std::filesystem::path(ARCHI_BINARY_DIR) / "tests/program/scratch";
  std::filesystem::create_directories(dir);
  return dir / name;
}

TEST(LoadProgram, MissingFileNamesThePath) {
  const auto file = scratch("does-not-exist.ngc");
  std::filesystem::remove(file);
  const ParsedProgram p = load_program(file);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().line, 0);
  EXPECT_NE(p.error().message.find(file.string()), std::string::npos) << p.error().message;
  EXPECT_NE(p.error().message.find("no such file"), std::string::npos) << p.error().message;
  EXPECT_EQ(to_string(p.error()), p.error().message);
}

TEST(LoadProgram, DirectoryIsNotAProgram) {
  const ParsedProgram p = load_program(scratch("x").parent_path());
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("not a regular file"), std::string::npos) << p.error().message;
}

TEST(LoadProgram, ReadsWhatParseProgramReads) {
  const auto file = scratch("square.ngc");
  const char* text = "G21 G90\r\nG1 X10 F600\r\nY10\r\nM2\r\n";
  std::ofstream(file, std::ios::binary) << text;
  const ParsedProgram from_file = load_program(file);
  ASSERT_TRUE(from_file.ok()) << to_string(from_file.error());
  const ParsedProgram from_text = parse_program(text);
  ASSERT_EQ(from_file->blocks.size(), from_text->blocks.size());
  EXPECT_DOUBLE_EQ(from_file->blocks[2].y_mm->value, 10.0);
}

TEST(LoadProgram, ErrorsInAFileKeepTheirLine) {
  const auto file = scratch("bad.ngc");
  std::ofstream(file, std::ios::binary) << "G0 X1\nG0 X2 Z1\nM2\n";
  const ParsedProgram p = load_program(file);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().line, 2);
  EXPECT_EQ(p.error().column, 7);
}

TEST(LoadProgram, UnreadableFile) {
  const auto file = scratch("locked.ngc");
  std::ofstream(file) << "G0 X1\nM2\n";
  std::filesystem::permissions(file, std::filesystem::perms::none);
  if (std::ifstream(file).is_open()) {
    std::filesystem::permissions(file, std::filesystem::perms::owner_all);
    GTEST_SKIP() << "running with privileges that read any file (root): cannot test this";
  }
  const ParsedProgram p = load_program(file);
  std::filesystem::permissions(file, std::filesystem::perms::owner_all);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().line, 0);
  EXPECT_NE(p.error().message.find("permission"), std::string::npos) << p.error().message;
}

/// Every block of `text` as blocks_from_text gives them, or its first error.
ProgramResult<Program> blocks_read_from(const std::string& text) {
  return all_blocks(blocks_from_text(text));
}

TEST(BlocksFromText, GivesTheBlocksParseProgramGives) {
  const std::string text =
      "(pocket)\r\nG21 G90 G64 P0.02\r\nG1 X10 F600\r\n\r\nY10\r\nG0 X0 Y0\r\nM2";
  const ParsedProgram whole = parse_program(text);
  ASSERT_TRUE(whole.ok()) << to_string(whole.error());
  const ProgramResult<Program> read = blocks_read_from(text);
  ASSERT_TRUE(read.ok()) << to_string(read.error());
  ASSERT_EQ(read->blocks.size(), whole->blocks.size());
  for (std::size_t k = 0; k < whole->blocks.size(); ++k) {
    EXPECT_EQ(read->blocks[k].line, whole->blocks[k].line);
    EXPECT_EQ(read->blocks[k].column, whole->blocks[k].column);
    EXPECT_EQ(read->blocks[k].motion, whole->blocks[k].motion);
    EXPECT_EQ(read->blocks[k].feed_mm_per_min, whole->blocks[k].feed_mm_per_min);
  }
}

TEST(BlocksFromText, ErrorsKeepTheirLineAndColumnAsParseProgramGivesThem) {
  for (const std::string text :
       {"G0 X1\nG0 X2 Z1\nM2\n", "G0 X1\nG1 X2\n", "", "(only)\n", "G0 X1\nM2\nG0 X2\n"}) {
    const ParsedProgram whole = parse_program(text);
    const ProgramResult<Program> read = blocks_read_from(text);
    ASSERT_EQ(read.ok(), whole.ok()) << text;
    if (whole.ok()) continue;
    EXPECT_EQ(read.error().line, whole.error().line) << text;
    EXPECT_EQ(read.error().column, whole.error().column) << text;
    EXPECT_EQ(read.error().message, whole.error().message) << text;
  }
}

}  // namespace
}  // namespace archi
