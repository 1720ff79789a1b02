// The spindle output alone: on at the rpm of the segment that runs when it says M3, off when
// none runs or it says M5, and a log line only when that changes.
#include "spindle_output.hpp"

#include <gtest/gtest.h>

#include <string>

namespace archi {
namespace {

Segment with_spindle(Spindle s, double rpm) {
  Segment seg;
  seg.spindle = s;
  seg.spindle_rpm = rpm;
  return seg;
}

std::string changed(SpindleOutput& spindle, const Segment* running) {
  MessageText t;
  if (!spindle.update(running, t)) return "unchanged";
  return std::string(t.view());
}

TEST(SpindleOutput, ItTurnsOnAtTheRunningSegmentsRpmAndOffWithoutOne) {
  SpindleOutput spindle;
  EXPECT_EQ(changed(spindle, nullptr), "unchanged") << "it starts off";
  const Segment m3 = with_spindle(Spindle::clockwise, 12000.0);
  EXPECT_EQ(changed(spindle, &m3), "spindle on (M3 S12000)");
  EXPECT_TRUE(spindle.on());
  EXPECT_EQ(spindle.rpm(), 12000.0);
  EXPECT_EQ(changed(spindle, &m3), "unchanged");
  const Segment slower = with_spindle(Spindle::clockwise, 8000.0);
  EXPECT_EQ(changed(spindle, &slower), "spindle on (M3 S8000)");
  EXPECT_EQ(changed(spindle, nullptr), "spindle off") << "no program runs: off";
  EXPECT_FALSE(spindle.on());
  EXPECT_EQ(spindle.rpm(), 0.0);
}

TEST(SpindleOutput, ASegmentWithM5TurnsItOffWhateverItsRpm) {
  SpindleOutput spindle;
  const Segment m3 = with_spindle(Spindle::clockwise, 12000.0);
  changed(spindle, &m3);
  const Segment m5 = with_spindle(Spindle::off, 12000.0);
  EXPECT_EQ(changed(spindle, &m5), "spindle off");
  EXPECT_EQ(spindle.rpm(), 0.0);
  EXPECT_EQ(changed(spindle, &m5), "unchanged");
}

TEST(SpindleOutput, TheStatusShowsItsState) {
  SpindleOutput spindle;
  const Segment m3 = with_spindle(Spindle::clockwise, 9000.0);
  changed(spindle, &m3);
  StatusSnapshot st{};
  spindle.fill_status(st);
  EXPECT_TRUE(st.spindle_on);
  EXPECT_EQ(st.spindle_rpm, 9000.0);
}

}  // namespace
}  // namespace archi
