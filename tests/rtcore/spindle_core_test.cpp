// The spindle, tick by tick: a program's M3 reaches the drives and the status when its segment
// starts, and a stop, an e-stop or the program's end turn it off.
#include <gtest/gtest.h>

#include "archi/trajectory/path.hpp"
#include "core_harness.hpp"

namespace archi {
namespace {

using test::CoreHarness;
using test::kPaperEnd;
using test::kPaperStart;

/// The simulated plant, recording what the core asks of the spindle.
class RecordingDrives : public SimulatedDrives {
 public:
  using SimulatedDrives::SimulatedDrives;
  void set_spindle(bool on) override { spindle = on; }
  bool spindle = false;
};

/// Two segments: the first with the spindle off, the second with M3 S12000.
void load_program(CoreHarness& h) {
  const Pose mid(1.15, -0.55, radians(45.0));
  Segment a = line_segment(kPaperStart, mid, 0.5);
  Segment b = line_segment(mid, kPaperEnd, 0.5);
  b.spindle = Spindle::clockwise;
  b.spindle_rpm = 12000.0;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_begin)));
  ASSERT_TRUE(h.accepted(Command::program_segment(a)));
  ASSERT_TRUE(h.accepted(Command::program_segment(b)));
  const auto r = h.send(Command::make(CommandKind::program_commit));
  ASSERT_TRUE(r && r->accepted) << (r ? r->message() : "no reply");
}

bool spindle_flag(const CoreHarness& h) { return (h.core->last_sample().flags & kSpindleOn) != 0; }

TEST(Spindle, OnWhenItsSegmentStartsOffAtTheProgramsEnd) {
  CoreHarness h;
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  load_program(h);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_start)));
  int first = 0, second = 0, off_in_first = 0, on_in_second = 0;
  while (h.core->state() == CoreState::moving) {
    h.ticks(1);
    const int segment = h.shared->status.load().program_segment;
    if (h.core->state() != CoreState::moving) break;
    if (segment == 0) ++first, off_in_first += spindle_flag(h) ? 0 : 1;
    if (segment == 1) ++second, on_in_second += spindle_flag(h) ? 1 : 0;
  }
  EXPECT_GT(first, 500);  // 0.5 s each at 2 kHz
  EXPECT_GT(second, 500);
  EXPECT_EQ(off_in_first, first);
  // The status names the segment up to 20 ticks late: the flag is on from its first tick.
  EXPECT_GE(on_in_second, second - 20);
  EXPECT_GT(on_in_second, 500);
  h.ticks(25);
  EXPECT_FALSE(spindle_flag(h)) << "off once the program has ended";
  const StatusSnapshot s = h.shared->status.load();
  EXPECT_FALSE(s.spindle_on);
  EXPECT_EQ(s.spindle_rpm, 0.0);
}

TEST(Spindle, AnEstopTurnsItOffAtOnceAndTheBackendIsTold) {
  CoreHarness h;
  RecordingDrives drives(h.config, kPaperStart);
  h.core = std::make_unique<Core>(h.config, drives, h.shared->areas(), h.planner, h.log,
                                  CoreHarness::make_settings());
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::enable)));
  load_program(h);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::program_start)));
  for (int i = 0; i < 4000 && !drives.spindle; ++i) h.ticks(1);
  ASSERT_TRUE(drives.spindle) << "on in the second segment";
  h.ticks(25);
  const StatusSnapshot on = h.shared->status.load();
  EXPECT_TRUE(on.spindle_on);
  EXPECT_EQ(on.spindle_rpm, 12000.0);
  ASSERT_TRUE(h.accepted(Command::make(CommandKind::estop)));
  EXPECT_FALSE(drives.spindle) << "off in the tick the e-stop came";
  EXPECT_FALSE(spindle_flag(h));
}

}  // namespace
}  // namespace archi
