#pragma once
// The client holding the command channel, as the core sees it (docs/design.md "Shared-memory
// protocol"): which connection holds it, the protocol version it announced, its heartbeat on
// the core's clock, and the e-stop requests any client may make. A holder that goes, or goes
// quiet, while the machine jogs or moves is a lost console: the core stops the machine.
#include <cstdint>

#include "archi/protocol/core_state.hpp"
#include "archi/protocol/layout.hpp"
#include "fixed_text.hpp"
#include "log_ring.hpp"

namespace archi {

class ClientWatch {
 public:
  /// `console_timeout`: s without the holder's heartbeat, while jogging or moving, before the
  /// console counts as lost. E-stop requests made before now are not counted.
  ClientWatch(SharedAreas shared, LogRing& log, double console_timeout);

  /// What one look at the client slot found.
  struct Findings {
    bool changed = false;  ///< the holder or its announced version changed (the status too)
    bool lost = false;     ///< the console is lost while jogging or moving: `why` says how
    MessageText why;
  };

  /// This tick's look at the client slot, at `now_ns` (the core's clock) with the machine in
  /// `state`. A new holder: the commands queued by the previous one are dropped and the
  /// header names the new one. Logs what changed. Real-time.
  Findings watch(std::int64_t now_ns, CoreState state);

  /// A client asked for an e-stop since the last call (logged at `now_ns`). Real-time.
  bool estop_requested(std::int64_t now_ns);

  /// The holder's connection token, 0 if none.
  [[nodiscard]] std::uint64_t holder() const { return token_; }
  /// Its pid as the kernel gave it to the core, 0 if unknown.
  [[nodiscard]] std::int32_t pid() const { return pid_; }
  /// The protocol version it announced (this core's own until it announces one).
  [[nodiscard]] std::uint32_t version() const { return version_; }
  /// The last version announced that was not this core's, 0 if none.
  [[nodiscard]] std::uint32_t rejected_version() const { return rejected_version_; }

 private:
  SharedAreas shared_;
  LogRing& log_;
  double console_timeout_;
  std::uint64_t token_ = 0;
  std::int32_t pid_ = 0;
  std::uint32_t version_ = kProtocolVersion;
  std::uint32_t rejected_version_ = 0;
  std::uint64_t beat_ = 0;            ///< the holder's heartbeat counter, last seen
  std::int64_t beat_changed_ns_ = 0;  ///< core clock when it last changed
  std::uint64_t estop_seen_ = 0;
  bool lost_reported_ = false;
};

}  // namespace archi
