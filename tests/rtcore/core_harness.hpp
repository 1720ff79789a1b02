#pragma once
#include <chrono>
#include <thread>
// The core driven tick by tick in one process, against the simulated plant, with the test
// playing the client through the same shared-memory areas (allocated in process memory) and
// its own clock (500 µs per tick), and serving the planner between ticks.
#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <vector>

#include "archi/plant/simulated_drives.hpp"
#include "archi/protocol/layout.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "core.hpp"

namespace archi::test {

inline const Pose kPaperStart = kPaperMoveStart;
inline const Pose kPaperEnd = kPaperMoveEnd;

/// Both areas in process memory, seen as one client holding token kToken sees them.
struct InProcessAreas {
  static constexpr std::uint64_t kToken = 42;

  /// The replies tagged for kToken, oldest first, from where the last pop left off.
  class Replies {
   public:
    explicit Replies(const CoreArea& core) : core_(core) {}
    std::optional<CommandReply> pop() {
      ReplyRecord r;
      std::uint64_t lost = 0;
      while (core_.replies.read(cursor_, &r, 1, lost) == 1)
        if (r.token == kToken) return r.reply;
      return std::nullopt;
    }

   private:
    const CoreArea& core_;
    std::uint64_t cursor_ = 0;
  };

  InProcessAreas()
      : core_area(std::make_unique<CoreArea>()),
        command_area(std::make_unique<CommandArea>()),
        client(command_area->client),
        commands(command_area->commands),
        status(core_area->status),
        replies(*core_area) {
    core_area->header.core_pid = 4240;
    core_area->connections.pid[0].store(4242);
    core_area->connections.token[0].store(kToken);
  }
  SharedAreas areas() { return SharedAreas{*core_area, *command_area}; }

  std::unique_ptr<CoreArea> core_area;
  std::unique_ptr<CommandArea> command_area;
  ClientSlot& client;
  SpscRing<Command, kCommandRingSize>& commands;
  Seqlock<StatusSnapshot>& status;
  Replies replies;
};

struct CoreHarness {
  explicit CoreHarness(const Pose& start = kPaperStart,
                       const MachineConfig& machine = MachineConfig{},
                       const CoreSettings& settings = make_settings())
      : config(machine),
        drives(config, start),
        shared(std::make_unique<InProcessAreas>()),
        planner(config.machine),
        core(std::make_unique<Core>(config, drives, shared->areas(), planner, log, settings)) {
    now_ns = monotonic_ns();
    attach();
  }

  static CoreSettings make_settings() {
    CoreSettings s;
    s.pose_hint = kPaperStart;
    return s;
  }

  /// Takes the command channel as a client of the right version would.
  void attach(std::uint32_t version = kProtocolVersion) {
    shared->client.hello_version.store(version);
    shared->client.pid.store(4242);
    shared->client.token.store(InProcessAreas::kToken);
    heartbeat();
  }
  void heartbeat() { shared->client.heartbeat.fetch_add(1); }

  /// One tick at the next grid instant; the planner is served first when `serve`.
  void tick(bool serve = true) {
    if (serve && serve_planner) planner.serve_once();
    TickTiming t;
    now_ns += period_ns;
    t.wake_ns = now_ns;
    t.period_ns = period_ns;
    core->tick(t);
  }
  void ticks(int n, bool beat = true) {
    for (int i = 0; i < n; ++i) {
      if (beat) heartbeat();
      tick();
    }
  }

  /// Puts `c` in the command ring without ticking (the core reads it at its next tick); its
  /// sequence number, or 0 if the ring is full.
  std::uint64_t post(Command c) {
    c.sequence = ++sequence;
    c.checksum = command_checksum(c);
    return shared->commands.push(c) ? c.sequence : 0;
  }

  /// Sends `c` and ticks until its reply comes (at most 200 ticks).
  std::optional<CommandReply> send(const Command& c) {
    // As a client does: nothing is sent before the core serves this holder (one tick).
    for (int i = 0;
         i < 2 && shared->core_area->header.holder_token.load() != shared->client.token.load(); ++i)
      tick();
    const std::uint64_t posted = post(c);
    if (posted == 0) return std::nullopt;
    // Moves and programs are answered once the planner thread has checked them: on a busy
    // machine that can take longer than 200 fast ticks, so after those, tick at about the
    // real rate until a deadline.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    for (int i = 0; std::chrono::steady_clock::now() < deadline; ++i) {
      heartbeat();
      tick();
      while (auto r = shared->replies.pop())
        if (r->sequence == posted) return r;
      if (i >= 200) std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    return std::nullopt;
  }
  bool accepted(const Command& c) {
    auto r = send(c);
    return r && r->accepted;
  }

  Pose pose() const { return from_wire(core->last_sample().measured); }
  Pose desired() const { return from_wire(core->last_sample().desired); }

  MachineConfig config;
  SimulatedDrives drives;
  std::unique_ptr<InProcessAreas> shared;
  Planner planner;
  LogRing log;
  std::unique_ptr<Core> core;
  std::int64_t now_ns = 0;
  std::int64_t period_ns = 500'000;
  std::uint32_t sequence = 0;
  bool serve_planner = true;  ///< false: another thread serves the planner
};

// Commands queued and replies looked for without the harness's send(), for tests that place
// a command between the steps of a tick or a plan check.

/// Queues `c` without ticking; its sequence number.
inline std::uint32_t push(CoreHarness& h, Command c) {
  c.sequence = ++h.sequence;
  c.checksum = command_checksum(c);
  EXPECT_TRUE(h.shared->commands.push(c));
  return c.sequence;
}

inline constexpr std::uint64_t kHolder = test::InProcessAreas::kToken;
inline constexpr std::uint64_t kOtherHolder = kHolder + 1;  ///< a token with no open connection

/// Every reply to `sequence` the core addressed to `token`, oldest first.
inline std::vector<CommandReply> replies_for(CoreHarness& h, std::uint32_t sequence,
                                             std::uint64_t token = kHolder) {
  std::vector<CommandReply> out;
  std::uint64_t cursor = 0, lost = 0;
  ReplyRecord r;
  while (h.shared->core_area->replies.read(cursor, &r, 1, lost) == 1)
    if (r.token == token && r.reply.sequence == sequence) out.push_back(r.reply);
  return out;
}

/// The reply to `sequence` if the core has sent it.
inline std::optional<CommandReply> reply_to(CoreHarness& h, std::uint32_t sequence,
                                            std::uint64_t token = kHolder) {
  const std::vector<CommandReply> all = replies_for(h, sequence, token);
  if (all.empty()) return std::nullopt;
  return all.front();
}

/// Ticks (heartbeat on, planner not served) until the reply to `sequence` comes, at most `limit`.
inline std::optional<CommandReply> tick_until_reply(CoreHarness& h, std::uint32_t sequence,
                                                    std::uint64_t token = kHolder, int limit = 50) {
  for (int i = 0; i < limit; ++i) {
    h.heartbeat();
    h.tick(false);
    if (auto r = reply_to(h, sequence, token)) return r;
  }
  return std::nullopt;
}

}  // namespace archi::test
