// Reading program files: a missing or unusable file is an error on line 0 that names it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "archi/program/parse_program.hpp"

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

}  // namespace
}  // namespace archi
