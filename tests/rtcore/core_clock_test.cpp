// The core's clock alone: core time starts at the first tick's wake-up, and the ticks count.
#include "core_clock.hpp"

#include <gtest/gtest.h>

namespace archi {
namespace {

constexpr std::int64_t kBoot = 123'456'789'000;  ///< ns, CLOCK_MONOTONIC at the first wake-up

TEST(CoreClock, CoreTimeStartsAtTheFirstWakeUp) {
  CoreClock clock;
  EXPECT_TRUE(clock.first_tick());
  clock.wake(kBoot);
  EXPECT_EQ(clock.now(), 0.0);
  EXPECT_EQ(clock.now_ns(), kBoot);
  EXPECT_EQ(clock.tick(), 0u);
  clock.tick_done();
  EXPECT_FALSE(clock.first_tick());
  clock.wake(kBoot + 500'000);
  EXPECT_DOUBLE_EQ(clock.now(), 0.0005);
  EXPECT_EQ(clock.now_ns(), kBoot + 500'000);
  EXPECT_EQ(clock.tick(), 1u);
}

TEST(CoreClock, ALateTickReadsTheWallClockNotTheTickCount) {
  CoreClock clock;
  clock.wake(kBoot);
  clock.tick_done();
  clock.wake(kBoot + 3'000'000'000);  // the second tick three seconds later
  EXPECT_DOUBLE_EQ(clock.now(), 3.0);
  clock.tick_done();
  clock.wake(kBoot + 3'000'500'000);
  EXPECT_DOUBLE_EQ(clock.now(), 3.0005) << "the start stays the first tick's";
  EXPECT_EQ(clock.tick(), 2u);
}

}  // namespace
}  // namespace archi
