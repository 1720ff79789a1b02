// The homing sequence alone, fed what Core gives it each tick: where the nacelle is, whether
// every reference is found, whether the jog stopped at the workspace boundary. The search
// fails once it has gone the travel allowed from where it started, or at the boundary, and
// the status shows each step.
#include "homing_sequence.hpp"

#include <gtest/gtest.h>

namespace archi {
namespace {

using Seek = HomingSequence::Seek;
using Step = HomingSequence::Step;

constexpr double kTravel = 0.3;  ///< m a search may go

/// References found for drives 2 and 4 only.
HomeReferences two_found() {
  HomeReferences home;
  DriveReadout in;
  in.home_active = 0b1010;
  home.observe(in, in.position);
  return home;
}

TEST(HomingSequence, ItStartsHomedOrNotAsTheCoreIsTold) {
  const HomingSequence homed(true);
  EXPECT_TRUE(homed.homed());
  EXPECT_FALSE(homed.active());
  EXPECT_EQ(homed.text(), "no homing needed");
  const HomingSequence not_homed(false);
  EXPECT_FALSE(not_homed.homed());
  EXPECT_EQ(not_homed.text(), "not homed: positions assumed at the park pose; run home");
}

TEST(HomingSequence, ASearchRunsUntilEveryReferenceIsFoundThenSettles) {
  HomingSequence homing(true);
  MessageText t;
  homing.start(0.9, 0.02, t);
  EXPECT_EQ(t.view(), "homing: all drives toward -x at 20.0 mm/s until the home references");
  EXPECT_EQ(homing.text(), t.view());
  EXPECT_FALSE(homing.homed()) << "the positions are not trusted during the search";
  EXPECT_EQ(homing.step(), Step::seeking);
  const HomeReferences home = two_found();
  EXPECT_EQ(homing.seek(false, 0.8, false, kTravel, home), Seek::searching);
  EXPECT_EQ(homing.step(), Step::seeking);
  EXPECT_EQ(homing.seek(true, 0.7, false, kTravel, home), Seek::found);
  EXPECT_EQ(homing.step(), Step::settling);
  EXPECT_EQ(homing.text(), "homing: all references found, settling");
}

TEST(HomingSequence, ASearchFailsPastItsTravelFromWhereItStarted) {
  HomingSequence homing(false);
  MessageText t;
  homing.start(0.5, 0.02, t);
  const HomeReferences home = two_found();
  EXPECT_EQ(homing.seek(false, 0.25, false, kTravel, home), Seek::searching) << "0.25 m gone";
  EXPECT_EQ(homing.seek(false, 0.19, false, kTravel, home), Seek::failed) << "0.31 m gone";
  EXPECT_EQ(homing.step(), Step::idle);
  EXPECT_FALSE(homing.homed());
  EXPECT_EQ(homing.text(),
            "homing failed: no home reference on drive(s) 1 3 within 0.300 m of travel; not homed");
}

TEST(HomingSequence, ASearchFailsAtTheWorkspaceBoundaryAfterTheTravelItHadGone) {
  HomingSequence homing(false);
  MessageText t;
  homing.start(0.4, 0.02, t);
  EXPECT_EQ(homing.seek(false, 0.28, true, kTravel, two_found()), Seek::failed);
  EXPECT_EQ(homing.step(), Step::idle);
  EXPECT_EQ(homing.text(),
            "homing failed: no home reference on drive(s) 1 3 within 0.120 m of travel (workspace "
            "boundary); not homed");
}

TEST(HomingSequence, ReferencedItGoesToTheSafePoseAndEndsThere) {
  HomingSequence homing(false);
  MessageText t;
  homing.start(0.9, 0.02, t);
  homing.seek(true, 0.7, false, kTravel, two_found());
  homing.referenced();
  EXPECT_TRUE(homing.homed());
  homing.to_safe_pose("homed (corrections 1, 2, 3, 4 mm); to the safe pose");
  EXPECT_EQ(homing.step(), Step::to_safe_pose);
  EXPECT_TRUE(homing.active());
  StatusSnapshot st;
  homing.fill_status(st);
  EXPECT_TRUE(st.homed);
  EXPECT_EQ(st.homing, 3);
  EXPECT_EQ(st.homing_message(), "homed (corrections 1, 2, 3, 4 mm); to the safe pose");
  homing.end("homed, at the safe pose");
  EXPECT_FALSE(homing.active());
  EXPECT_TRUE(homing.homed());
  homing.fill_status(st);
  EXPECT_EQ(st.homing, 0);
  EXPECT_EQ(st.homing_message(), "homed, at the safe pose");
}

TEST(HomingSequence, ALostEncoderLeavesThePositionsNotReferenced) {
  HomingSequence homing(true);
  homing.encoder_lost(2);
  EXPECT_FALSE(homing.homed());
  EXPECT_EQ(homing.text(), "not homed: the encoder of drive 3 was lost; run home");
  StatusSnapshot st;
  st.homed = true;
  homing.fill_status(st);
  EXPECT_FALSE(st.homed);
}

}  // namespace
}  // namespace archi
