// The work offsets the core keeps, alone: what set_work_offset and select_work_offset change
// and say, that each change goes to the store, and what the status says about where the table
// is kept, a failed write included.
#include "work_offset_keeper.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace archi {
namespace {

namespace fs = std::filesystem;

std::string status_text(const WorkOffsetKeeper& keeper) {
  StatusSnapshot st{};
  keeper.fill_status(st);
  return std::string(st.work_offsets_message());
}

struct WorkOffsetKeeperTest : ::testing::Test {
  WorkOffsetKeeperTest() {
    dir = fs::temp_directory_path() /
          ("archi-keeper-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
           "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~WorkOffsetKeeperTest() override { fs::remove_all(dir); }

  fs::path dir;
  WorkOffsetKeeper keeper;
};

TEST_F(WorkOffsetKeeperTest, WithoutAStoreItSaysTheTableIsNotKept) {
  EXPECT_EQ(status_text(keeper), "not kept: this core has no state file");
  EXPECT_EQ(keeper.table(), WorkOffsets{});
}

TEST_F(WorkOffsetKeeperTest, SetChangesTheSystemItNamesOrTheG92Shift) {
  MessageText t;
  keeper.change(Command::set_work_offset(2, Pose(0.1, -0.2, 0.0)), t);
  EXPECT_EQ(keeper.table().system[1], to_wire(Pose(0.1, -0.2, 0.0)));
  EXPECT_EQ(keeper.table().system[0], Vec3{}) << "G54 unchanged";
  EXPECT_EQ(keeper.table().active, 1) << "setting G55 does not select it";
  EXPECT_EQ(std::string(t.view()).rfind("G55 set to (100.0 mm, -200.0 mm", 0), 0u) << t.view();

  MessageText g92;
  keeper.change(Command::set_work_offset(kG92Shift, Pose(0.0, 0.0, 0.5)), g92);
  EXPECT_EQ(keeper.table().g92, to_wire(Pose(0.0, 0.0, 0.5)));
  EXPECT_EQ(std::string(g92.view()).rfind("G92 set to (", 0), 0u) << g92.view();
}

TEST_F(WorkOffsetKeeperTest, SelectMakesASystemTheActiveOne) {
  MessageText t;
  keeper.change(Command::select_work_offset(6), t);
  EXPECT_EQ(keeper.table().active, 6);
  EXPECT_EQ(t.view(), "G59 active");
  StatusSnapshot st{};
  keeper.fill_status(st);
  EXPECT_EQ(st.work_offsets.active, 6);
}

TEST_F(WorkOffsetKeeperTest, EachChangeGoesToTheStore) {
  WorkOffsetStore store(dir / kWorkOffsetFileName);
  WorkOffsets start{};
  start.active = 3;
  keeper.keep(start, &store, "kept in the state file");
  EXPECT_EQ(status_text(keeper), "kept in the state file");
  EXPECT_EQ(keeper.table().active, 3);
  MessageText t;
  keeper.change(Command::set_work_offset(3, Pose(0.25, 0.0, 0.0)), t);
  store.save_pending(stderr, "test");
  const WorkOffsetFile file = read_work_offsets(store.file());
  EXPECT_TRUE(file.found);
  EXPECT_EQ(file.table, keeper.table());
  EXPECT_EQ(file.table.system[2], to_wire(Pose(0.25, 0.0, 0.0)));
}

TEST_F(WorkOffsetKeeperTest, AFailedWriteIsWhatTheStatusSays) {
  std::ofstream(dir / "a-file") << "not a directory";
  WorkOffsetStore store(dir / "a-file" / kWorkOffsetFileName);
  keeper.keep(WorkOffsets{}, &store, "kept in the state file");
  MessageText t;
  keeper.change(Command::select_work_offset(2), t);
  std::FILE* log = std::tmpfile();
  ASSERT_NE(log, nullptr);
  store.save_pending(log, "test");
  std::fclose(log);
  ASSERT_EQ(store.failures(), 1u);
  EXPECT_EQ(status_text(keeper).rfind("NOT SAVED: the state file could not be written", 0), 0u);
}

}  // namespace
}  // namespace archi
