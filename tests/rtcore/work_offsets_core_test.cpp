// The core's work offset table, tick by tick: set and select at rest only, a loaded program
// planned with the old table unloaded, each change handed to the state file's writer (served
// here between ticks, as the service thread does), and the commands' field checks.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "archi/trajectory/path.hpp"
#include "core_harness.hpp"

namespace archi {
namespace {

using test::CoreHarness;
using test::kPaperEnd;
using test::kPaperStart;

std::filesystem::path temporary_state_file() {
  static int n = 0;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("archi-offsets-core-" + std::to_string(getpid()) + "-" + std::to_string(++n));
  std::filesystem::create_directories(dir);
  return dir / kWorkOffsetFileName;
}

TEST(WorkOffsetCore, SetAndSelectReachTheStatusAndTheStateFile) {
  CoreHarness h;
  const std::filesystem::path file = temporary_state_file();
  WorkOffsetStore store(file);
  h.core->keep_work_offsets(WorkOffsets{}, &store, "kept in the test's file");

  const Pose g55(0.1, -0.2, radians(30.0));
  auto r = h.send(Command::set_work_offset(2, g55));
  ASSERT_TRUE(r && r->accepted) << (r ? r->message() : "no reply");
  EXPECT_NE(r->message().find("G55 set to (100.0 mm, -200.0 mm, 30.00 deg)"), std::string::npos)
      << r->message();
  r = h.send(Command::select_work_offset(2));
  ASSERT_TRUE(r && r->accepted) << (r ? r->message() : "no reply");
  const Pose shift(0.001, 0.002, 0.0);
  ASSERT_TRUE(h.accepted(Command::set_work_offset(kG92Shift, shift)));
  h.ticks(25);  // a status snapshot

  const StatusSnapshot s = h.shared->status.load();
  EXPECT_EQ(s.work_offsets.active, 2);
  EXPECT_EQ(from_wire(s.work_offsets.system[1]), g55);
  EXPECT_EQ(from_wire(s.work_offsets.g92), shift);
  EXPECT_EQ(s.work_offsets_message(), "kept in the test's file");

  EXPECT_FALSE(std::filesystem::exists(file)) << "the tick never writes the file itself";
  store.save_pending(stderr, "test: ");
  const WorkOffsetFile read = read_work_offsets(file);
  EXPECT_TRUE(read.found);
  EXPECT_TRUE(read.problem.empty()) << read.problem;
  EXPECT_EQ(read.table, s.work_offsets) << "the latest table, bit for bit";
  std::filesystem::remove_all(file.parent_path());
}

TEST(WorkOffsetCore, AStateFileThatCannotBeWrittenShowsInTheStatus) {
  CoreHarness h;
  const std::filesystem::path dir = temporary_state_file().parent_path();
  std::ofstream(dir / "a-file") << "not a directory\n";
  WorkOffsetStore store(dir / "a-file" / kWorkOffsetFileName);
  h.core->keep_work_offsets(WorkOffsets{}, &store, "kept in a file");
  ASSERT_TRUE(h.accepted(Command::set_work_offset(1, Pose(0.1, 0.0, 0.0))));
  store.save_pending(stderr, "test: ");
  h.ticks(25);
  const StatusSnapshot s = h.shared->status.load();
  EXPECT_NE(s.work_offsets_message().find("NOT SAVED"), std::string::npos)
      << s.work_offsets_message();
  EXPECT_EQ(s.work_offsets.system[0][0], 0.1) << "the offset holds while the core runs";
  std::filesystem::remove_all(dir);
}

TEST(WorkOffsetCore, RefusedWhileTheMachineMovesAndUnchecked) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::move(kPaperEnd, 0.4, Profile::sine_ramp)));
  ASSERT_EQ(h.core->state(), CoreState::moving);
  auto r = h.send(Command::set_work_offset(1, Pose(0.1, 0.0, 0.0)));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, RejectReason::wrong_state) << r->message();
  EXPECT_NE(r->message().find("at rest"), std::string::npos) << r->message();
  r = h.send(Command::select_work_offset(3));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, RejectReason::wrong_state);
  EXPECT_EQ(h.core->work_offsets(), WorkOffsets{}) << "a refused command changes nothing";
}

TEST(WorkOffsetCore, FieldsAreChecked) {
  CoreHarness h;
  const Pose ok(0.1, 0.0, 0.0);
  struct Case {
    Command command;
    RejectReason reason;
  };
  const Case cases[] = {
      {Command::set_work_offset(7, ok), RejectReason::unknown_value},
      {Command::set_work_offset(-1, ok), RejectReason::unknown_value},
      {Command::set_work_offset(1, Pose(std::nan(""), 0.0, 0.0)), RejectReason::not_finite},
      {Command::set_work_offset(1, Pose(1001.0, 0.0, 0.0)), RejectReason::out_of_range},
      {Command::set_work_offset(kG92Shift, Pose(0.0, 0.0, 1e5)), RejectReason::out_of_range},
      {Command::select_work_offset(kG92Shift), RejectReason::unknown_value},
      {Command::select_work_offset(7), RejectReason::unknown_value},
  };
  for (const Case& c : cases) {
    const auto r = h.send(c.command);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->reason, c.reason) << r->message();
  }
  EXPECT_EQ(h.core->work_offsets(), WorkOffsets{});
}

TEST(WorkOffsetCore, ALoadedProgramPlannedWithTheOldTableIsUnloaded) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_begin)));
  ASSERT_TRUE(h.accepted(Command::program_segment(line_segment(kPaperStart, kPaperEnd, 1.0))));
  const auto committed = h.send(Command::make(CommandKind::program_commit));
  ASSERT_TRUE(committed && committed->accepted);
  const auto r = h.send(Command::set_work_offset(1, Pose(0.01, 0.0, 0.0)));
  ASSERT_TRUE(r && r->accepted);
  EXPECT_NE(r->message().find("load it again"), std::string::npos) << r->message();
  const auto start = h.send(Command::make(CommandKind::program_start));
  ASSERT_TRUE(start);
  EXPECT_EQ(start->reason, RejectReason::program_invalid) << start->message();
}

}  // namespace
}  // namespace archi
