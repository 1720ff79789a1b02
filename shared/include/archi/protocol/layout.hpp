#pragma once
// The shared-memory segment, byte for byte. The core creates it (shared_segment.hpp), owns it
// and removes it on exit. The first 24 bytes (magic, version, size) never change between
// protocol versions, so any two builds can tell each other apart before reading more.
//
//   SegmentHeader     magic, protocol version, layout size, owner pid, core heartbeat
//   ClientSlot        who holds the command channel, its hello version and heartbeat, e-stop
//   commands          client → core, SpscRing<Command, 64>
//   replies           core → client, SpscRing<CommandReply, 64>
//   status            Seqlock<StatusSnapshot>, about 50 Hz
//   telemetry         BroadcastRing<TelemetrySample, 8192>: 4.1 s at 2 kHz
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
inline constexpr std::uint32_t kProtocolVersion = 2;

struct SegmentHeader {
  // Frozen across versions.
  std::uint64_t magic = 0;
  std::uint32_t protocol_version = 0;
  std::uint32_t reserved = 0;
  std::uint64_t layout_size = 0;  ///< sizeof(SharedLayout) of the core that made it
  // From here on, this version's layout.
  std::int32_t owner_pid = 0;     ///< the core's process id
  std::atomic<std::uint32_t> ready{0};  ///< 1 once the core has initialised everything
  std::atomic<std::uint64_t> core_heartbeat{0};    ///< the core's tick counter
  std::atomic<std::int64_t> core_heartbeat_ns{0};  ///< CLOCK_MONOTONIC of its last tick (ns)
};

struct ClientSlot {
  std::atomic<std::int32_t> pid{0};              ///< command channel holder, 0 if none
  std::atomic<std::uint32_t> hello_version{0};   ///< the holder's protocol version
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

inline constexpr std::size_t kCommandRingSize = 64;
inline constexpr std::size_t kTelemetryRingSize = 8192;

struct SharedLayout {
  SegmentHeader header;
  ClientSlot client;
  SpscRing<Command, kCommandRingSize> commands;
  SpscRing<CommandReply, kCommandRingSize> replies;
  Seqlock<StatusSnapshot> status;
  BroadcastRing<TelemetrySample, kTelemetryRingSize> telemetry;
};

static_assert(std::is_standard_layout_v<SharedLayout>);
static_assert(std::is_trivially_destructible_v<SharedLayout>);
static_assert(std::is_trivially_copyable_v<Command>);
static_assert(std::is_trivially_copyable_v<CommandReply>);
static_assert(std::is_trivially_copyable_v<TelemetrySample>);
static_assert(std::is_trivially_copyable_v<StatusSnapshot>);
static_assert(offsetof(SegmentHeader, magic) == 0 && offsetof(SegmentHeader, protocol_version) == 8 &&
              offsetof(SegmentHeader, layout_size) == 16);

/// CLOCK_MONOTONIC in ns: the time base both processes stamp heartbeats with. Real-time.
std::int64_t monotonic_ns() noexcept;

}  // namespace archi
