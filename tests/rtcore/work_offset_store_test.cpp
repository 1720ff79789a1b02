// The work offsets' state file: exact round trip, a missing file, and files the core must not
// trust (not TOML, another program's, out of range), which it sets aside and names.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "work_offset_store.hpp"

namespace archi {
namespace {

class WorkOffsetStateFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("archi-offsets-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path file() const { return dir_ / kWorkOffsetFileName; }
  void write(const std::string& text) const { std::ofstream(file()) << text; }

  void expect_refused(const std::string& text, const std::string& says) const {
    SCOPED_TRACE(text);
    write(text);
    const WorkOffsetFile read = read_work_offsets(file());
    EXPECT_TRUE(read.found);
    EXPECT_EQ(read.table, WorkOffsets{}) << "nothing of a refused file is used";
    EXPECT_NE(read.problem.find(file().string()), std::string::npos) << read.problem;
    EXPECT_NE(read.problem.find(says), std::string::npos) << read.problem;
    EXPECT_NE(read.problem.find("archi-ctl offset"), std::string::npos) << read.problem;
    EXPECT_FALSE(std::filesystem::exists(file())) << "set aside, not overwritten later";
    EXPECT_TRUE(std::filesystem::exists(file().string() + ".bad"));
  }

  std::filesystem::path dir_;
};

TEST_F(WorkOffsetStateFile, MissingIsAllZeroWithoutAProblem) {
  const WorkOffsetFile read = read_work_offsets(file());
  EXPECT_FALSE(read.found);
  EXPECT_TRUE(read.problem.empty());
  EXPECT_EQ(read.table, WorkOffsets{});
  EXPECT_EQ(read.table.active, 1);
}

TEST_F(WorkOffsetStateFile, RoundTripIsExact) {
  WorkOffsets t;
  t.active = 4;
  for (int k = 0; k < kWorkSystems; ++k)
    t.system[static_cast<std::size_t>(k)] = {0.1 * (k + 1) / 3.0, -1.0 / (k + 7.0),
                                             radians(30.0 * k + 0.1)};
  t.g92 = {1e-9, -123.456789, radians(-720.0)};
  write_work_offsets(file(), t);
  const WorkOffsetFile read = read_work_offsets(file());
  EXPECT_TRUE(read.found);
  EXPECT_TRUE(read.problem.empty()) << read.problem;
  EXPECT_EQ(read.table, t);
  EXPECT_FALSE(std::filesystem::exists(file().string() + ".new")) << "no temporary file left";
}

TEST_F(WorkOffsetStateFile, MalformedOrForeignFilesAreRefusedNamed) {
  expect_refused("this is not [toml", "is not valid TOML");
  expect_refused("[server]\nport = 80\n", "is not an ARCHI work-offset file");
  WorkOffsets t;
  write_work_offsets(file(), t);
  std::string good;
  {
    std::ifstream in(file());
    good.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  expect_refused(replaced("version = 1", "version = 2"), "format version");
  expect_refused(replaced("active = \"G54\"", "active = \"G60\""), "no active system");
  expect_refused(replaced("[G56]\nx_m = 0", "[G56]\nx_m = \"zero\""), "[G56] x_m");
  expect_refused(replaced("[G92]\nx_m = 0", "[G92]\nx_m = 5000"), "beyond");
  expect_refused(replaced("[G57]\n", "[G57]\nz_m = 0\n"), "unknown key 'z_m'");
  expect_refused(replaced("[G58]\nx_m = 0\n", "[G58]\n"), "[G58] x_m is missing");
}

TEST_F(WorkOffsetStateFile, AMissingDirectoryIsMade) {
  const std::filesystem::path deeper = dir_ / "state" / "archi" / kWorkOffsetFileName;
  WorkOffsets t;
  t.active = 3;
  write_work_offsets(deeper, t);
  EXPECT_EQ(read_work_offsets(deeper).table, t);
}

TEST_F(WorkOffsetStateFile, AnUnwritableDirectoryIsAnErrorNamingTheFile) {
  std::ofstream(dir_ / "a-file") << "not a directory\n";
  const std::filesystem::path missing = dir_ / "a-file" / kWorkOffsetFileName;
  try {
    write_work_offsets(missing, WorkOffsets{});
    FAIL() << "written into a missing directory";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.parent_path().string()), std::string::npos)
        << e.what();
  }
  WorkOffsetStore store(missing);
  WorkOffsets t;
  t.active = 2;
  store.publish(t);
  store.save_pending(stderr, "test: ");
  EXPECT_EQ(store.failures(), 1u);
  store.save_pending(stderr, "test: ");
  EXPECT_EQ(store.failures(), 1u) << "written again only at the next change";
}

}  // namespace
}  // namespace archi
