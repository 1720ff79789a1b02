#pragma once
// The console's side of the shared-memory protocol: connect to a running archi-rtcore (its
// socket on machine `name`, core_connection.hpp), read its status and telemetry, send it
// commands.
//
//   auto core = archi::CoreClient::connect("archi");
//   core.enable();
//   auto r = core.move_to(archi::Pose(1.35, -0.65, 0.0), 0.4, archi::Profile::sine_ramp);
//   if (!r.accepted) std::cerr << r.message();
//
// Any number of clients may read status and telemetry; one at a time holds the command
// channel (taken on the first send, released on destruction or `detach()`). The holder is
// a connection (its token), not a process: two CoreClient objects in one process never both
// hold it, and a reply is accepted only if it carries this connection's token and sequence. The
// holder must call heartbeat() (or send something) at least every 100 ms: if its heartbeat stops
// for more than kConsoleTimeout while the machine moves or jogs, the core brings it to a controlled
// stop and latches "console lost". Releasing the channel while the machine moves or jogs is the
// same loss, unless the holder hands the motion over explicitly
// (`detach(Detach::let_motion_finish)`). E-stop needs no command channel: request_estop()
// works from any client, any thread, at any time. One CoreClient is used from one thread at
// a time (request_estop() excepted).
#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "archi/protocol/command.hpp"
#include "archi/protocol/protocol_error.hpp"
#include "archi/protocol/status.hpp"
#include "archi/protocol/telemetry.hpp"
#include "archi/protocol/timeouts.hpp"

namespace archi {

inline constexpr const char* kDefaultShmName = "archi";

struct CoreArea;
struct CommandArea;
class CoreConnection;

/// What releasing the command channel does to a motion in progress.
enum class Detach : std::uint8_t {
  stop_motion,        ///< the core treats it as a lost console: controlled stop, fault latched
  let_motion_finish,  ///< hand the motion over: a move or program runs to its end, a jog to
                      ///< the end of its lease
};

struct TelemetryRead {
  std::size_t count = 0;      ///< samples written to the output, oldest first
  std::uint64_t dropped = 0;  ///< samples overwritten before this client read them
};

class CoreClient {
 public:
  /// Connects to the core on machine `shm_name`. Throws ProtocolError saying which: no core
  /// (nothing holds the name), something that is not an ARCHI core, another protocol version
  /// (both versions named), another layout size (both named), refused (not in the core's
  /// group), or a core that is not running its loop.
  static CoreClient connect(const std::string& shm_name = kDefaultShmName);

  CoreClient(CoreClient&&) noexcept;
  CoreClient& operator=(CoreClient&&) noexcept;
  ~CoreClient();  ///< releases the command channel if held

  /// A consistent copy of the core's status (seqlock; retries while the core writes it).
  StatusSnapshot status() const;

  /// Sends one command and waits for its reply. Fills in sequence and checksum. Takes the
  /// command channel if no live client holds it. Throws ProtocolError when another live
  /// client holds the channel, the command ring stays full, or no reply comes in the time
  /// the command needs (core lost or stalled): 200 ms, and for a move or a program commit
  /// also the core's plan check of its motion (1 s + 200 ms per second of motion; the
  /// heartbeats go on meanwhile, and a core lost meanwhile ends the wait). A rejection is not
  /// an exception: see reply.accepted.
  CommandReply send(Command command);

  CommandReply enable();
  CommandReply disable();
  /// Raises the e-stop request the core polls every tick (works without the command
  /// channel) and, if this client can take the channel, also sends an estop command and
  /// returns its reply; otherwise returns an accepted reply with sequence 0.
  CommandReply estop();
  /// Only raises the e-stop request the core polls every tick: no command channel, no
  /// waiting, safe from any thread while another uses this client. The core reacts within
  /// one tick.
  void request_estop() noexcept;
  CommandReply reset();
  /// At rest or jogging the change is immediate. During a move or a program the core first
  /// checks the rest of the motion under the new strategy (about 2 ms per second of it): the
  /// reply waits for that, and a refusal names the drive and the force it would exceed.
  CommandReply select_strategy(Strategy strategy, double preload_N = 0.0);
  /// Straight move from the current setpoint to `target` (m, m, rad) in `duration_s`. The
  /// core plan-checks it first (about 4 ms per second of motion): the reply waits for that.
  CommandReply move_to(const Pose& target, double duration_s, Profile profile = Profile::sine_ramp);
  /// Loads a program that fits the core (at most kProgramCapacity segments): program_begin,
  /// its segments, program_commit. Returns the first rejection, or the commit's reply. A
  /// longer program streams (protocol/program_feed.hpp).
  CommandReply send_program(std::span<const Segment> segments);
  /// One program_segment each, pipelined (up to the command ring's depth in flight, so that
  /// the core takes several a tick). Returns the first rejection, or the last reply.
  CommandReply send_segments(std::span<const Segment> segments);
  CommandReply start_program();
  CommandReply pause_program();
  CommandReply resume_program();
  /// Stops a move or a program along its path, then holds (no fault).
  CommandReply stop_program();
  CommandReply set_feed_override(double ratio);
  /// On: a running program pauses at the end of each block; resume_program() runs the next.
  CommandReply set_single_block(bool on);
  /// Jog at `velocity` (m/s, m/s, rad/s) for `lease_s`; call again before the lease ends to
  /// keep going, with zero velocity (or stop renewing) to stop.
  CommandReply jog(const PoseRate& velocity, double lease_s = kDefaultJogLease);
  CommandReply set_gains(const std::array<double, 3>& kp, const std::array<double, 3>& kd);
  /// A command that changes nothing: measures the round trip through the core's tick.
  CommandReply ping();
  /// Starts the homing sequence (answered at once; follow it in status().homing / homed).
  CommandReply home();
  /// Sets work system `system` (1..6: G54..G59; kG92Shift: the G92 shift) to `offset`
  /// (m, m, rad), at rest; the core keeps it across restarts (status().work_offsets).
  CommandReply set_work_offset(int system, const Pose& offset);
  /// Makes `system` (1..6) the active work system, at rest.
  CommandReply select_work_offset(int system);

  /// Telemetry samples published since the previous call (since connect for the first),
  /// at most out.size() of them. Samples the core overwrote before they were read are
  /// counted in `dropped` and skipped.
  TelemetryRead read_telemetry(std::span<TelemetrySample> out);
  /// Forget unread telemetry: the next read starts with the next sample published.
  void skip_telemetry();
  std::uint64_t telemetry_dropped_total() const { return dropped_total_; }

  /// The core's connection is open, and its tick counter has changed within kCoreTimeout
  /// on this client's clock (and the time the core stamped is that recent too).
  bool core_alive() const;
  /// Tells the core this client is alive (bumps a counter the core watches on its own clock).
  /// Only the holder of the command channel has a heartbeat the core watches; for any other
  /// client this does nothing.
  void heartbeat();

  /// Releases the command channel. By default (and on destruction) a motion or jog in
  /// progress is stopped by the core as a lost console; `Detach::let_motion_finish` hands it
  /// over instead.
  void detach(Detach mode = Detach::stop_motion);
  bool holds_channel() const { return holds_channel_; }

  const std::string& shm_name() const { return name_; }

 private:
  CoreClient(std::string name, std::unique_ptr<CoreConnection> connection);
  bool take_channel();
  std::uint32_t next_sequence();
  CommandReply call(CommandKind kind);
  std::int32_t holder_pid() const;

  std::string name_;
  std::unique_ptr<CoreConnection> connection_;
  const CoreArea* core_ = nullptr;
  CommandArea* command_ = nullptr;
  std::uint64_t token_ = 0;
  std::uint64_t telemetry_cursor_ = 0;
  std::uint64_t reply_cursor_ = 0;
  std::uint64_t dropped_total_ = 0;
  std::uint16_t sequence_counter_ = 0;             ///< sequences: (token mod 2^16) << 16 | counter
  mutable std::uint64_t core_tick_seen_ = 0;       ///< the core's tick counter, last seen
  mutable std::int64_t core_tick_changed_ns_ = 0;  ///< this client's clock when it changed
  double program_motion_s_ = 0.0;  ///< durations of the segments sent since program_begin
  bool holds_channel_ = false;
};

}  // namespace archi
