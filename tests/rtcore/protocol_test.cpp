// The lock-free channels of the protocol, in one process: they must never hand out a torn or
// misnumbered record, and must count what they lose.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include "archi/protocol/broadcast_ring.hpp"
#include "archi/protocol/command.hpp"
#include "archi/protocol/layout.hpp"
#include "archi/protocol/seqlock.hpp"
#include "archi/protocol/spsc_ring.hpp"

namespace archi {
namespace {

/// Every word equal: a torn copy shows as words that differ.
struct Stamp {
  std::uint64_t words[16];
  static Stamp of(std::uint64_t n) {
    Stamp s;
    for (auto& w : s.words) w = n;
    return s;
  }
  bool consistent() const {
    for (auto w : words)
      if (w != words[0]) return false;
    return true;
  }
};

TEST(SpscRing, KeepsOrderAndRefusesWhenFull) {
  SpscRing<Stamp, 8> ring;
  for (std::uint64_t i = 0; i < 8; ++i) EXPECT_TRUE(ring.push(Stamp::of(i)));
  EXPECT_FALSE(ring.push(Stamp::of(99)));
  for (std::uint64_t i = 0; i < 8; ++i) {
    auto s = ring.pop();
    ASSERT_TRUE(s);
    EXPECT_EQ(s->words[0], i);
  }
  EXPECT_FALSE(ring.pop());
}

TEST(SpscRing, TwoThreadsLoseNothing) {
  auto ring = std::make_unique<SpscRing<Stamp, 64>>();
  constexpr std::uint64_t kCount = 200000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount; ++i)
      while (!ring->push(Stamp::of(i))) std::this_thread::yield();
  });
  std::uint64_t expected = 0;
  while (expected < kCount) {
    if (auto s = ring->pop()) {
      ASSERT_TRUE(s->consistent());
      ASSERT_EQ(s->words[0], expected);
      ++expected;
    }
  }
  producer.join();
}

TEST(BroadcastRing, ReaderThatFallsBehindCountsWhatItLost) {
  auto ring = std::make_unique<BroadcastRing<Stamp, 16>>();
  std::uint64_t cursor = 0, dropped = 0;
  for (std::uint64_t i = 0; i < 40; ++i) ring->publish(Stamp::of(i));
  Stamp out[64];
  const std::size_t n = ring->read(cursor, out, 64, dropped);
  EXPECT_EQ(n, 16u);
  EXPECT_EQ(dropped, 24u);
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(out[i].words[0], 24 + i);
  EXPECT_EQ(cursor, 40u);
  EXPECT_EQ(ring->read(cursor, out, 64, dropped), 0u);
}

TEST(BroadcastRing, ConcurrentReaderSeesOnlyWholeRecordsInOrder) {
  auto ring = std::make_unique<BroadcastRing<Stamp, 64>>();
  constexpr std::uint64_t kCount = 300000;
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount; ++i) ring->publish(Stamp::of(i));
    done = true;
  });
  std::uint64_t cursor = 0, dropped = 0, read = 0, last = 0;
  bool first = true;
  Stamp out[32];
  while (!done || cursor < ring->published()) {
    const std::size_t n = ring->read(cursor, out, 32, dropped);
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_TRUE(out[i].consistent());
      if (!first) {
        ASSERT_GT(out[i].words[0], last);
      }
      last = out[i].words[0];
      first = false;
    }
    read += n;
  }
  producer.join();
  // Every record is either read or counted as dropped, never both, never neither.
  EXPECT_EQ(read + dropped, kCount);
}

// Concurrent by construction: the writer starts only once the reader runs and keeps writing
// until the reader has made kReads consistent reads and seen kVersions distinct versions, so
// however the two threads are scheduled the reader copies while the writer writes. Bounded:
// both give up after kLimit, and the test then says what was missing.
TEST(Seqlock, ReaderNeverSeesATornSnapshot) {
  constexpr std::uint64_t kReads = 200000;
  constexpr std::uint64_t kVersions = 50;
  constexpr auto kLimit = std::chrono::seconds(30);
  auto lock = std::make_unique<Seqlock<Stamp>>();
  lock->store(Stamp::of(0));
  std::atomic<bool> reader_started{false}, reader_done{false};
  std::atomic<std::uint64_t> written{0};
  const auto give_up = std::chrono::steady_clock::now() + kLimit;
  std::thread writer([&] {
    while (!reader_started.load() && std::chrono::steady_clock::now() < give_up)
      std::this_thread::yield();
    std::uint64_t i = 0;
    while (!reader_done.load(std::memory_order_relaxed)) {
      lock->store(Stamp::of(++i));
      if (i % 1024 == 0 && std::chrono::steady_clock::now() > give_up) break;
      // A pause after each write (the core writes once a tick): writing back to back, the
      // writer starved the reader under ThreadSanitizer (116,000 reads in 30 s). The pause is
      // a few copies long, so reads still fall on writes often (they retry, or would tear).
      for (int k = 0; k < 256 && !reader_done.load(std::memory_order_relaxed); ++k) {
      }
    }
    written = i;
  });
  std::uint64_t reads = 0, versions = 0, torn = 0, backwards = 0, last = 0;
  reader_started = true;
  while (reads < kReads || versions < kVersions) {
    const Stamp s = lock->load();
    if (!s.consistent()) ++torn;
    if (s.words[0] < last) ++backwards;
    if (s.words[0] != last) ++versions;
    last = s.words[0];
    ++reads;
    if (reads % 1024 == 0 && std::chrono::steady_clock::now() > give_up) break;
  }
  reader_done = true;
  writer.join();
  std::cout << "[measured] seqlock: " << reads << " reads saw " << versions << " versions of "
            << written.load() << " written\n";
  EXPECT_EQ(torn, 0u) << "torn snapshots";
  EXPECT_EQ(backwards, 0u) << "versions read out of order";
  EXPECT_GE(reads, kReads) << "the reader ran out of time (" << kLimit.count() << " s)";
  EXPECT_GE(versions, kVersions) << "the reader did not see the writer write (" << kLimit.count()
                                 << " s)";
}

TEST(Command, ChecksumCatchesAChangedField) {
  Command c = Command::move(Pose(1.35, -0.65, 0.0), 0.4, Profile::sine_ramp);
  c.sequence = 7;
  c.checksum = command_checksum(c);
  EXPECT_EQ(command_checksum(c), c.checksum);
  Command damaged = c;
  damaged.pose[0] = 1.36;
  EXPECT_NE(command_checksum(damaged), c.checksum);
  damaged = c;
  damaged.sequence = 8;
  EXPECT_NE(command_checksum(damaged), c.checksum);
}

TEST(Command, SegmentSurvivesTheWire) {
  Segment s;
  s.kind = SegmentKind::arc;
  s.profile = Profile::quintic;
  s.start = Pose(1.0, -0.5, 0.1);
  s.end = Pose(1.2, -0.6, 0.2);
  s.center = Eigen::Vector2d(1.1, -0.55);
  s.direction = -1;
  s.duration = 0.7;
  s.source_line = 12;
  const Segment back = from_wire(to_wire(s));
  EXPECT_EQ(back.kind, s.kind);
  EXPECT_EQ(back.profile, s.profile);
  EXPECT_EQ(back.start, s.start);
  EXPECT_EQ(back.end, s.end);
  EXPECT_EQ(back.center, s.center);
  EXPECT_EQ(back.direction, s.direction);
  EXPECT_EQ(back.duration, s.duration);
  EXPECT_EQ(back.source_line, s.source_line);
}

TEST(Layout, TelemetryRingHoldsSecondsOfTicks) {
  // A console reading at 30 Hz needs 67 ticks per read at 2 kHz; the ring holds 4 s.
  EXPECT_GE(kTelemetryRingSize * 0.0005, 4.0);
  EXPECT_EQ(sizeof(CommandReply) % 8, 0u);
}

/// A core and a console that refuse each other name their versions: each must be placed in
/// docs/design.md's "Versions", and this build's must be the last there.
TEST(Layout, ThisVersionIsTheLastOneTheDesignDocumentPlaces) {
  std::ifstream in(ARCHI_SOURCE_DIR "/docs/design.md");
  ASSERT_TRUE(in) << "docs/design.md";
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const std::size_t from = doc.find("**Versions.**");
  ASSERT_NE(from, std::string::npos) << "no \"Versions\" in docs/design.md";
  const std::string versions = doc.substr(from, doc.find("\n## ", from) - from);
  const std::string v = std::to_string(kProtocolVersion);
  const std::string next = std::to_string(kProtocolVersion + 1);
  EXPECT_NE(versions.find("\n" + v + ". "), std::string::npos)
      << "protocol " << v << " (layout.hpp) is not in docs/design.md's Versions";
  EXPECT_EQ(versions.find("\n" + next + ". "), std::string::npos)
      << "docs/design.md places a version " << next << " this build does not speak";
}

}  // namespace
}  // namespace archi
