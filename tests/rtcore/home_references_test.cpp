// What a homing search finds, tick by tick, against a simulated search whose true positions
// the test knows: four drives with unknown encoder offsets move in −x at the homing speed;
// each home switch closes where its drive's true position passes the switch, and an index
// pulse comes every 5 mm of travel. The correction HomeReferences takes must map every later
// raw position to the true one, within the travel of one tick.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "archi/config/hardware_settings.hpp"
#include "home_references.hpp"

namespace archi {
namespace {

constexpr double kDt = 0.0005;    // s: one tick
constexpr double kSpeed = 0.02;   // m/s, toward lower positions
constexpr double kIndex = 0.005;  // m between index pulses

struct Search {
  std::array<double, kDrives> switch_position = HomingSettings{}.switch_position;
  DrivePositions offset{0.0123, -0.0871, 0.0402, -0.0005};  ///< true = raw + offset
  DrivePositions truth{0.26, 1.63, 0.15, 1.67};             ///< true positions now
  std::uint8_t index_wired = 0;

  /// One tick: every drive moves kSpeed·kDt down; the readout as the backend reads it.
  DriveReadout step() {
    const DrivePositions before = truth;
    truth.array() -= kSpeed * kDt;
    DriveReadout r;
    r.position = truth - offset;
    r.home_wired = 0xF;
    r.index_wired = index_wired;
    for (int i = 0; i < kDrives; ++i) {
      const auto bit = static_cast<std::uint8_t>(1u << i);
      if (truth[i] <= switch_position[static_cast<std::size_t>(i)]) r.home_active |= bit;
      // A pulse where the travel crossed a multiple of kIndex (of the raw scale: the encoder's).
      if (std::floor((before[i] - offset[i]) / kIndex) != std::floor(r.position[i] / kIndex))
        r.index_active |= bit;
    }
    return r;
  }
};

TEST(HomeReferences, TheSwitchEdgesGiveTheTruePositionsToWithinOneTicksTravel) {
  Search search;
  HomeReferences home;
  home.clear();
  DriveReadout r;
  int ticks = 0;
  do {
    r = search.step();
    ASSERT_LT(++ticks, 20000) << "references never all found";
  } while (!home.observe(r, r.position));
  home.take(search.switch_position);
  for (int k = 0; k < 100; ++k) r = search.step();
  const DrivePositions error = home.corrected(r.position) - search.truth;
  EXPECT_LT(error.cwiseAbs().maxCoeff(), kSpeed * kDt + 1e-12) << error.transpose();
  home.forget();
  EXPECT_EQ(home.corrected(r.position), r.position);
}

TEST(HomeReferences, WithAnIndexWiredItsFirstPulseAfterTheSwitchIsTheReference) {
  Search search;
  search.index_wired = 0b0100;  // drive 3
  HomeReferences home;
  home.clear();
  DriveReadout r;
  bool index_before_switch = false;
  double raw_at_first_index_after_switch = NAN;
  for (int ticks = 0;; ++ticks) {
    ASSERT_LT(ticks, 20000) << "references never all found";
    r = search.step();
    const bool index = (r.index_active & 0b0100) != 0, closed = (r.home_active & 0b0100) != 0;
    if (index && !closed) index_before_switch = true;
    if (index && closed && std::isnan(raw_at_first_index_after_switch))
      raw_at_first_index_after_switch = r.position[2];
    if (home.observe(r, r.position)) break;
  }
  ASSERT_TRUE(index_before_switch) << "the search must meet an index before the switch";
  ASSERT_FALSE(std::isnan(raw_at_first_index_after_switch));
  home.take(search.switch_position);
  // The switch position of drive 3 names its index pulse, not the switch's edge.
  EXPECT_NEAR(home.corrected(r.position)[2] - r.position[2],
              search.switch_position[2] - raw_at_first_index_after_switch, 1e-12);
}

TEST(HomeReferences, AFoundReferenceStaysAndTheMissingDrivesAreNamed) {
  HomeReferences home;
  home.clear();
  DriveReadout r;
  r.position = DrivePositions(0.1, 0.2, 0.3, 0.4);
  r.home_active = 0b0010;  // drive 2's switch
  EXPECT_FALSE(home.observe(r, r.position));
  EXPECT_EQ(home.found(), 0b0010);
  MessageText missing;
  home.name_missing(missing);
  EXPECT_EQ(missing.view(), " 1 3 4");
  // The switch bounces open and closed again further on: drive 2's reference does not move.
  r.position = DrivePositions(0.09, 0.19, 0.29, 0.39);
  r.home_active = 0b1111;
  EXPECT_TRUE(home.observe(r, r.position));
  home.take({1.0, 1.0, 1.0, 1.0});
  EXPECT_NEAR(home.correction()[1], 1.0 - 0.2, 1e-15);
  EXPECT_NEAR(home.correction()[0], 1.0 - 0.09, 1e-15);
  // A new search finds nothing until its own edges.
  home.clear();
  EXPECT_EQ(home.found(), 0);
}

}  // namespace
}  // namespace archi
