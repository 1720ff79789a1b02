#pragma once
// The shared memory between the core and its clients, byte for byte: two areas, each a sealed
// memfd the core creates and hands to each client over its socket (core_endpoint.hpp,
// core_connection.hpp). Neither can be truncated or grown by anyone, so no access to them
// can ever fault.
//
//   CoreArea     written by the core only; clients map it read-only (F_SEAL_FUTURE_WRITE)
//     CoreHeader        magic, protocol version, both area sizes, core pid, tick counter
//     connections       the clients the core serves: token and pid from the kernel
//     replies           BroadcastRing<ReplyRecord, 256>, each reply tagged with a token
//     status            Seqlock<StatusSnapshot>, about 100 Hz
//     telemetry         BroadcastRing<TelemetrySample, 8192>: 4.1 s at 2 kHz
//   CommandArea  written by clients; the core survives anything written there
//     ClientSlot        holder token and pid, hello version, heartbeat, handover, e-stop
//     commands          client → core, SpscRing<Command, 64>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "archi/protocol/broadcast_ring.hpp"
#include "archi/protocol/command.hpp"
#include "archi/protocol/seqlock.hpp"
#include "archi/protocol/spsc_ring.hpp"
#include "archi/protocol/status.hpp"
#include "archi/protocol/telemetry.hpp"

namespace archi {

inline constexpr std::uint64_t kProtocolMagic = 0x4d48534948435241ull;  // "ARCHISHM" little-endian
inline constexpr std::uint32_t kProtocolVersion = 10;  ///< docs/design.md, "Versions"

struct CoreHeader {
  std::uint64_t magic = 0;
  std::uint32_t protocol_version = 0;
  std::int32_t core_pid = 0;
  std::uint64_t core_area_size = 0;     ///< sizeof(CoreArea) of the core that made it
  std::uint64_t command_area_size = 0;  ///< sizeof(CommandArea)
  std::atomic<std::uint32_t> ready{0};  ///< 1 once the core has published its first tick
  std::uint32_t reserved = 0;
  std::atomic<std::uint64_t> core_heartbeat{0};    ///< the core's tick counter
  std::atomic<std::int64_t> core_heartbeat_ns{0};  ///< CLOCK_MONOTONIC of its last tick (ns)
  /// The holder token the core serves now: it has dropped the commands queued before it
  /// (a previous holder's). A new holder sends nothing until it sees its own token here.
  std::atomic<std::uint64_t> holder_token{0};
};

inline constexpr std::size_t kMaxConnections = 64;

/// The clients connected to the core's socket, written by its acceptor thread: a token the
/// core assigned to the connection and the pid the kernel gave for it (SO_PEERCRED). A
/// holder whose token is not here has closed its connection: its process is gone.
struct ConnectionTable {
  std::atomic<std::uint64_t> token[kMaxConnections]{};  ///< 0 for a free entry
  std::atomic<std::int32_t> pid[kMaxConnections]{};

  /// The pid of connection `t`, 0 if no such connection is open. Real-time (bounded scan).
  std::int32_t pid_of(std::uint64_t t) const noexcept {
    if (t == 0) return 0;
    for (std::size_t i = 0; i < kMaxConnections; ++i)
      if (token[i].load(std::memory_order_acquire) == t)
        return pid[i].load(std::memory_order_acquire);
    return 0;
  }
  bool open(std::uint64_t t) const noexcept { return pid_of(t) != 0; }
};

/// A reply and the holder token it was meant for: a client accepts only its own.
struct ReplyRecord {
  std::uint64_t token = 0;
  CommandReply reply;
};

inline constexpr std::size_t kReplyRingSize = 256;
inline constexpr std::size_t kCommandRingSize = 64;
inline constexpr std::size_t kTelemetryRingSize = 8192;

struct CoreArea {
  CoreHeader header;
  ConnectionTable connections;
  BroadcastRing<ReplyRecord, kReplyRingSize> replies;
  Seqlock<StatusSnapshot> status;
  BroadcastRing<TelemetrySample, kTelemetryRingSize> telemetry;
};

struct ClientSlot {
  /// The command channel's holder: the token of its connection, 0 if none. Taken with a
  /// compare-and-swap from 0 or from a token whose connection is closed.
  std::atomic<std::uint64_t> token{0};
  std::atomic<std::int32_t> pid{0};             ///< the holder's pid as it says (for messages)
  std::atomic<std::uint32_t> hello_version{0};  ///< the holder's protocol version
  /// Bumped by the holder. The core judges it on its own clock (when it last changed), never
  /// on a time the client writes.
  std::atomic<std::uint64_t> heartbeat{0};
  /// Set by a holder that releases the channel and explicitly leaves its motion running
  /// ("detach and let it finish"); cleared by the next holder. A holder that goes without it
  /// while the machine moves or jogs is a lost console.
  std::atomic<std::uint32_t> handover{0};
  std::atomic<std::uint32_t> reserved{0};
  std::atomic<std::uint64_t> estop_requests{0};  ///< any client may bump it; the core stops
};

struct CommandArea {
  ClientSlot client;
  SpscRing<Command, kCommandRingSize> commands;
};

/// Both areas as the core's loop sees them (its own rw mappings).
struct SharedAreas {
  CoreArea& core;
  CommandArea& command;
};

static_assert(std::is_standard_layout_v<CoreArea> && std::is_standard_layout_v<CommandArea>);
static_assert(std::is_trivially_destructible_v<CoreArea> &&
              std::is_trivially_destructible_v<CommandArea>);
static_assert(std::is_trivially_copyable_v<Command>);
static_assert(std::is_trivially_copyable_v<ReplyRecord>);
static_assert(std::is_trivially_copyable_v<TelemetrySample>);
static_assert(std::is_trivially_copyable_v<StatusSnapshot>);

/// CLOCK_MONOTONIC in ns: the time base both processes stamp heartbeats with. Real-time.
std::int64_t monotonic_ns() noexcept;

}  // namespace archi
