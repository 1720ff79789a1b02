// The degraded stop's state alone: what a drive failure is called, which feed ramp the stop
// takes when the force limit stands in the way at the normal one, why there is no stop, and
// what the fault's text says from its start to its end, fed plain readouts, checks and
// velocities. Whether three drives can hold a stop is degraded_stop_check_test.cpp's.
#include "degraded_stop_state.hpp"

#include <gtest/gtest.h>

#include <string>

namespace archi {
namespace {

constexpr double kLeast = 0.25;  ///< the least conditioning a stop may meet

std::string described(const DriveReadout& in) {
  MessageText t;
  DegradedStopState::describe_failure(in, t);
  return std::string(t.view());
}

TEST(DegradedStopState, AFailureIsNamedByItsDriveOrAsTheBackendsWhenNotOneDrivesAlone) {
  DriveReadout in;
  in.ok = false;
  in.faults = 2;
  in.failed_drives = 0b0010;
  EXPECT_EQ(described(in), "drive 2 amplifier fault (bits 2)");
  in.faults = 8;
  in.failed_drives = in.encoder_lost = 0b0100;
  EXPECT_EQ(described(in), "drive 3 encoder lost (bits 8)");
  in.faults = 5;
  in.failed_drives = 0b0101;
  in.encoder_lost = 0;
  EXPECT_EQ(described(in), "drive backend fault (bits 5)");
  in.failed_drives = 0;  // a limit switch, a failed read: no drive's own
  EXPECT_EQ(described(in), "drive backend fault (bits 5)");
}

/// A stop that the force limit holds back at ramps faster than `fastest` (1/s), and that
/// meets `conditioning` whatever its ramp; the ramps it was asked for, counted.
struct FakeCheck {
  double fastest = 0.0;
  double conditioning = 0.5;
  mutable int asked = 0;
  ThreeDriveStop operator()(double rate) const {
    ++asked;
    ThreeDriveStop s;
    s.min_conditioning = conditioning;
    s.peak_force = 100.0 * rate;
    s.feasible = conditioning >= kLeast && rate <= fastest + 1e-12;
    return s;
  }
};

TEST(DegradedStopState, TheNormalRampIsKeptWhenTheThreeDrivesHoldIt) {
  const FakeCheck check{.fastest = 10.0};
  double chosen = 0.0;
  EXPECT_TRUE(DegradedStopState::choose_ramp(10.0, kLeast, check, chosen).feasible);
  EXPECT_EQ(chosen, 10.0);
  EXPECT_EQ(check.asked, 1);
}

TEST(DegradedStopState, AboveTheForceLimitTheFirstGentlerRampThatHoldsIsTaken) {
  FakeCheck check{.fastest = 5.0};
  double chosen = 0.0;
  EXPECT_TRUE(DegradedStopState::choose_ramp(10.0, kLeast, check, chosen).feasible);
  EXPECT_EQ(chosen, 5.0);
  check = FakeCheck{.fastest = 3.0};
  EXPECT_TRUE(DegradedStopState::choose_ramp(10.0, kLeast, check, chosen).feasible);
  EXPECT_EQ(chosen, 2.5) << "a quarter of the normal ramp";
  check = FakeCheck{.fastest = 1.0};
  const ThreeDriveStop stop = DegradedStopState::choose_ramp(10.0, kLeast, check, chosen);
  EXPECT_FALSE(stop.feasible) << "no ramp gentler than a quarter: at most 4 times the time";
  EXPECT_EQ(check.asked, 3);
  EXPECT_EQ(stop.peak_force, 250.0) << "the gentlest ramp's check is the one said";
}

TEST(DegradedStopState, AGentlerRampIsNotTriedWhereTheDrivesArePoorlyConditioned) {
  const FakeCheck check{.fastest = 1.0, .conditioning = 0.1};
  double chosen = 0.0;
  EXPECT_FALSE(DegradedStopState::choose_ramp(10.0, kLeast, check, chosen).feasible);
  EXPECT_EQ(check.asked, 1) << "a gentler ramp only goes further along the path";
  EXPECT_EQ(chosen, 10.0);
}

TEST(DegradedStopState, TheRefusalSaysWhatStoodInTheWay) {
  ThreeDriveStop stop;
  stop.feasible = false;
  stop.past_checked_end = true;
  MessageText why;
  DegradedStopState::explain_refusal(stop, 1, kLeast, 1500.0, why);
  EXPECT_EQ(why.view(),
            "no degraded stop: it would run past the streamed program's checked segments");
  stop.past_checked_end = false;
  stop.min_conditioning = 0.12;
  why = MessageText{};
  DegradedStopState::explain_refusal(stop, 1, kLeast, 1500.0, why);
  EXPECT_EQ(why.view(), "no degraded stop: drives 1, 3, 4 poorly conditioned (|k2| 0.120 < 0.25)");
  stop.min_conditioning = 0.4;
  stop.peak_force = 1812.4;
  why = MessageText{};
  DegradedStopState::explain_refusal(stop, 3, kLeast, 1500.0, why);
  EXPECT_EQ(why.view(), "no degraded stop: would need 1812 N (limit 1500 N)");
}

TEST(DegradedStopState, FromItsStartToItsEndTheTextSaysWhatFailedAndHowFarTheNacelleCame) {
  DegradedStopState degraded;
  EXPECT_FALSE(degraded.active());
  EXPECT_EQ(degraded.drive(), -1);
  for (int i = 0; i < kDrives; ++i)
    EXPECT_FALSE(degraded.same_failure(static_cast<std::uint8_t>(1u << i))) << "no stop runs";
  ThreeDriveStop stop;
  stop.min_conditioning = 0.314;
  stop.peak_force = 612.3;
  MessageText t;
  degraded.begin(1, 5.0, "drive 2 amplifier fault (bits 2)", stop, t);
  EXPECT_EQ(
      t.view(),
      "drive 2 amplifier fault (bits 2): degraded stop on drives 1, 3, 4 (|k2| >= 0.31, 612 N)");
  EXPECT_EQ(degraded.drive(), 1);
  EXPECT_EQ(degraded.ramp_rate(), 5.0);
  EXPECT_TRUE(degraded.same_failure(0b0010));
  EXPECT_FALSE(degraded.same_failure(0b0110)) << "a second drive";
  EXPECT_FALSE(degraded.same_failure(0)) << "a fault not one drive's own";
  // 100 ticks of 1 ms at 0.5 m/s in the plane; θ's rate is no travel.
  for (int i = 0; i < 100; ++i) degraded.add_travel(PoseRate(0.3, -0.4, 2.0), 0.001);
  EXPECT_NEAR(degraded.travel(), 0.05, 1e-12);
  t = MessageText{};
  degraded.end_text(true, 0.133, t);
  EXPECT_EQ(t.view(),
            "drive 2 amplifier fault (bits 2); degraded stop on drives 1, 3, 4: at rest after 50.0 "
            "mm in 0.133 s");
  t = MessageText{};
  degraded.end_text(false, 2.0, t);
  EXPECT_EQ(t.view(),
            "drive 2 amplifier fault (bits 2); degraded stop on drives 1, 3, 4: not at rest in "
            "time, cut after 50.0 mm in 2.000 s");
  degraded.clear();
  EXPECT_FALSE(degraded.active());
  for (int i = 0; i < kDrives; ++i)
    EXPECT_FALSE(degraded.same_failure(static_cast<std::uint8_t>(1u << i))) << "four drives again";
  // The next stop starts from no travel, with its own failure.
  t = MessageText{};
  degraded.begin(3, 10.0, "drive 4 encoder lost (bits 16)", stop, t);
  EXPECT_EQ(degraded.travel(), 0.0);
  EXPECT_EQ(degraded.what(), "drive 4 encoder lost (bits 16)");
}

}  // namespace
}  // namespace archi
