// The publisher alone, on in-process shared memory: it writes the fields it is given, the
// timing it is given in the wire's range, and the status at its cadence.
#include "publisher.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <memory>

namespace archi {
namespace {

struct PublisherTest : ::testing::Test {
  PublisherTest() { area->header.core_pid = 4240; }

  /// The telemetry sample published last.
  TelemetrySample latest() const {
    const std::uint64_t published = area->telemetry.published();
    EXPECT_GT(published, 0u);
    std::uint64_t cursor = published - 1, lost = 0;
    TelemetrySample s;
    EXPECT_EQ(area->telemetry.read(cursor, &s, 1, lost), 1u);
    return s;
  }
  /// Tick `tick`'s sample, on time; counts the status fills.
  void tick(std::uint64_t tick) {
    TelemetrySample s;
    s.tick = tick;
    publisher.publish(s, TickTiming{}, 0, [this](StatusSnapshot& st) {
      ++fills;
      st.tick = fills;
    });
  }

  std::unique_ptr<CoreArea> area = std::make_unique<CoreArea>();
  Publisher publisher{*area};
  int fills = 0;
};

TEST_F(PublisherTest, TheSampleGoesOutAsGivenWithTheTicksTiming) {
  TelemetrySample s;
  s.tick = 5;
  s.time = 1.25;
  s.desired = {1.0, -0.5, 0.25};
  s.drive_force = {10.0, 20.0, 30.0, 40.0};
  s.feed = 0.75;
  s.flags = kDrivesEnabled | kSpindleOn | kOverrun;
  s.state = CoreState::moving;
  s.fault = FaultCode::none;
  s.strategy = Strategy::two_arm;
  s.program_line = 12;
  const TickTiming timing{
      .wake_ns = 123'456, .wake_latency_ns = -5, .period_ns = 3'000'000'000, .overrun = false};
  publisher.publish(s, timing, 700, [](StatusSnapshot&) {});
  const TelemetrySample out = latest();
  EXPECT_EQ(out.tick, 5u);
  EXPECT_EQ(out.time, 1.25);
  EXPECT_EQ(out.desired, s.desired);
  EXPECT_EQ(out.drive_force, s.drive_force);
  EXPECT_EQ(out.feed, 0.75);
  EXPECT_EQ(out.flags, kDrivesEnabled | kSpindleOn) << "no overrun this tick";
  EXPECT_EQ(out.state, CoreState::moving);
  EXPECT_EQ(out.strategy, Strategy::two_arm);
  EXPECT_EQ(out.program_line, 12);
  EXPECT_EQ(out.time_ns, 123'456);
  EXPECT_EQ(out.wake_latency_ns, 0u) << "an early wake-up is 0 on the wire";
  EXPECT_EQ(out.compute_ns, 700u);
  EXPECT_EQ(out.period_ns, static_cast<std::uint32_t>(std::numeric_limits<std::int32_t>::max()));
  EXPECT_EQ(publisher.last_sample().tick, 5u);

  s.flags = kDrivesEnabled;
  publisher.publish(s, TickTiming{.overrun = true}, 0, [](StatusSnapshot&) {});
  EXPECT_EQ(latest().flags, kDrivesEnabled | kOverrun) << "an overrun this tick";
}

TEST_F(PublisherTest, TheStatusGoesOutWhenItChangedOrEveryTwentyTicks) {
  EXPECT_EQ(area->header.ready.load(), 0u);
  tick(0);
  EXPECT_EQ(fills, 1) << "the first tick publishes the status";
  EXPECT_EQ(area->header.ready.load(), 1u);
  tick(1);
  EXPECT_EQ(fills, 1);
  publisher.status_changed();
  tick(2);
  EXPECT_EQ(fills, 2) << "changed";
  for (std::uint64_t t = 3; t < kStatusEvery; ++t) tick(t);
  EXPECT_EQ(fills, 2);
  tick(kStatusEvery);
  EXPECT_EQ(fills, 3) << "every twenty ticks";
  EXPECT_EQ(area->status.load().tick, 3u);
}

TEST_F(PublisherTest, TheStatusCarriesTheFieldsFilledAndTheProtocolsOwn) {
  tick(0);
  tick(1);
  publisher.publish_status([](StatusSnapshot& st) {
    st.uptime = 2.5;
    st.client_pid = 99;
    st.state = CoreState::fault;
  });
  const StatusSnapshot st = area->status.load();
  EXPECT_EQ(st.uptime, 2.5);
  EXPECT_EQ(st.client_pid, 99);
  EXPECT_EQ(st.state, CoreState::fault);
  EXPECT_EQ(st.protocol_version, kProtocolVersion);
  EXPECT_EQ(st.core_pid, 4240);
  EXPECT_EQ(st.telemetry_published, 2u);
}

TEST_F(PublisherTest, ReadyIsSetByTheFirstTickOnly) {
  tick(1);
  EXPECT_EQ(area->header.ready.load(), 0u);
}

}  // namespace
}  // namespace archi
