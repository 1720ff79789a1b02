#include "archi/protocol/client.hpp"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <string>

#include "archi/protocol/core_connection.hpp"
#include "archi/protocol/layout.hpp"

namespace archi {

namespace {

void pause_us(long us) {
  timespec t{0, us * 1000};
  nanosleep(&t, nullptr);
}

CommandReply local_reply(bool accepted, std::string_view text) {
  CommandReply r;
  r.accepted = accepted;
  copy_text(r.text, text);
  return r;
}

}  // namespace

CoreClient::CoreClient(std::string name, std::unique_ptr<CoreConnection> connection)
    : name_(std::move(name)),
      connection_(std::move(connection)),
      core_(&connection_->core()),
      command_(&connection_->command()),
      token_(connection_->token()) {
  telemetry_cursor_ = core_->telemetry.published();
  reply_cursor_ = core_->replies.published();
  core_tick_seen_ = core_->header.core_heartbeat.load(std::memory_order_acquire);
  core_tick_changed_ns_ = monotonic_ns();
}

CoreClient::CoreClient(CoreClient&& other) noexcept { *this = std::move(other); }

CoreClient& CoreClient::operator=(CoreClient&& other) noexcept {
  if (this != &other) {
    detach();
    name_ = std::move(other.name_);
    connection_ = std::move(other.connection_);
    core_ = other.core_;
    command_ = other.command_;
    token_ = other.token_;
    telemetry_cursor_ = other.telemetry_cursor_;
    reply_cursor_ = other.reply_cursor_;
    dropped_total_ = other.dropped_total_;
    sequence_counter_ = other.sequence_counter_;
    core_tick_seen_ = other.core_tick_seen_;
    core_tick_changed_ns_ = other.core_tick_changed_ns_;
    program_motion_s_ = other.program_motion_s_;
    holds_channel_ = other.holds_channel_;
    other.core_ = nullptr;
    other.command_ = nullptr;
    other.holds_channel_ = false;
  }
  return *this;
}

CoreClient::~CoreClient() { detach(); }

CoreClient CoreClient::connect(const std::string& shm_name) {
  CoreClient client(shm_name, CoreConnection::open(shm_name));
  if (!client.core_alive()) {
    throw ProtocolError("core pid " + std::to_string(client.core_->header.core_pid) + " on '" +
                        shm_name + "' is not running its loop (no heartbeat for " +
                        std::to_string(kCoreTimeout.count()) + " ms)");
  }
  return client;
}

StatusSnapshot CoreClient::status() const {
  StatusSnapshot s;
  const std::int64_t give_up = monotonic_ns() + 20'000'000;
  while (!core_->status.try_load(s)) {
    if (monotonic_ns() > give_up) {
      throw ProtocolError("the status on '" + name_ +
                          "' stays inconsistent: the core died while writing it");
    }
  }
  return s;
}

bool CoreClient::core_alive() const {
  if (!core_ || !connection_->open_now()) return false;  // the core's process is gone
  const CoreHeader& h = core_->header;
  const std::int64_t now = monotonic_ns();
  const std::uint64_t tick = h.core_heartbeat.load(std::memory_order_acquire);
  if (tick != core_tick_seen_) {
    core_tick_seen_ = tick;
    core_tick_changed_ns_ = now;
  }
  const std::int64_t timeout = std::chrono::nanoseconds(kCoreTimeout).count();
  const std::int64_t stamped_age = now - h.core_heartbeat_ns.load(std::memory_order_acquire);
  return now - core_tick_changed_ns_ < timeout && stamped_age < timeout;
}

void CoreClient::heartbeat() {
  if (!command_ || !holds_channel_) return;  // the slot's heartbeat is the holder's
  command_->client.heartbeat.fetch_add(1, std::memory_order_acq_rel);
}

std::int32_t CoreClient::holder_pid() const {
  return core_->connections.pid_of(command_->client.token.load(std::memory_order_acquire));
}

namespace {

constexpr std::chrono::milliseconds kReplyTimeout{200};

}  // namespace

bool CoreClient::take_channel() {
  ClientSlot& slot = command_->client;
  for (;;) {
    std::uint64_t holder = slot.token.load(std::memory_order_acquire);
    if (holder == token_) break;
    // Held by an open connection (this process's or another's): not ours to take. A holder
    // whose connection is closed is gone, whatever its pid has become since.
    if (holder != 0 && core_->connections.open(holder)) return false;
    // Announce this client's version and liveness before the core sees the new holder.
    slot.hello_version.store(kProtocolVersion, std::memory_order_release);
    slot.handover.store(0, std::memory_order_release);
    slot.pid.store(getpid(), std::memory_order_release);
    if (slot.token.compare_exchange_strong(holder, token_, std::memory_order_acq_rel)) break;
  }
  holds_channel_ = true;
  heartbeat();
  // The core drops what a previous holder queued, then says it serves this token: nothing is
  // sent before that, so nothing of ours is dropped and nothing of theirs runs for us.
  const std::int64_t deadline = monotonic_ns() + std::chrono::nanoseconds(kReplyTimeout).count();
  while (core_->header.holder_token.load(std::memory_order_acquire) != token_) {
    if (slot.token.load(std::memory_order_acquire) != token_) {
      holds_channel_ = false;  // overwritten meanwhile
      return false;
    }
    if (monotonic_ns() > deadline) {
      throw ProtocolError(std::string("the core on '") + name_ +
                          "' did not take this client as holder within " +
                          std::to_string(kReplyTimeout.count()) +
                          " ms: " + (core_alive() ? "the core is stalled" : "core lost"));
    }
    pause_us(20);
  }
  return true;
}

void CoreClient::detach(Detach mode) {
  if (!command_ || !holds_channel_) return;
  command_->client.handover.store(mode == Detach::let_motion_finish ? 1 : 0,
                                  std::memory_order_release);
  std::uint64_t me = token_;
  command_->client.token.compare_exchange_strong(me, 0, std::memory_order_acq_rel);
  holds_channel_ = false;
}

std::uint32_t CoreClient::next_sequence() {
  if (++sequence_counter_ == 0) sequence_counter_ = 1;
  return static_cast<std::uint32_t>(token_ & 0xffffu) << 16 | sequence_counter_;
}

namespace {

/// How long the core's plan check of `motion_s` seconds of motion may take: it samples the
/// motion every 0.5 ms, at the programmed feed and at the corners of every feed change (about
/// 4 ms of work per second of motion optimised, 40 ms under AddressSanitizer), with a margin
/// for a loaded machine; the core's planner gives up by itself after kPlanCheckTimeLimit. A
/// core that dies meanwhile is seen at once (send checks its heartbeat while it waits).
std::chrono::milliseconds plan_timeout(double motion_s) {
  const double s = std::isfinite(motion_s) && motion_s > 0.0 ? std::min(motion_s, 1.0e5) : 0.0;
  return std::chrono::milliseconds{1000 + static_cast<long>(200.0 * s)};
}

/// A strategy change during a move or a program waits for the core's check of the rest of the
/// motion, which the core bounds at kPlanCheckTimeLimit; at rest it is answered at the next tick.
constexpr std::chrono::milliseconds kStrategyChangeTimeout =
    kPlanCheckTimeLimit + std::chrono::seconds(1);

}  // namespace

CommandReply CoreClient::send(Command command) {
  if (!holds_channel_ && !take_channel()) {
    throw ProtocolError("the command channel of '" + name_ + "' is held by another client (pid " +
                        std::to_string(holder_pid()) +
                        "); close it first (e-stop works regardless)");
  }
  if (!core_alive())
    throw ProtocolError("core lost: no heartbeat from the core on '" + name_ + "'");
  if (command.kind == CommandKind::program_begin) program_motion_s_ = 0.0;
  if (command.kind == CommandKind::program_segment) program_motion_s_ += command.segment.duration;
  const std::chrono::milliseconds timeout =
      command.kind == CommandKind::move              ? plan_timeout(command.duration)
      : command.kind == CommandKind::program_commit  ? plan_timeout(program_motion_s_)
      : command.kind == CommandKind::select_strategy ? kStrategyChangeTimeout
                                                     : kReplyTimeout;
  command.sequence = next_sequence();
  command.checksum = command_checksum(command);
  heartbeat();
  const std::int64_t deadline = monotonic_ns() + std::chrono::nanoseconds(timeout).count();
  while (!command_->commands.push(command)) {
    if (monotonic_ns() > deadline) {
      throw ProtocolError("the core's command ring stays full: the core on '" + name_ +
                          "' does not read its commands");
    }
    pause_us(50);
  }
  // The core answers at its next tick (≤ 500 µs), a plan-checked command when its check is
  // done; poll every 20 µs until then. While a long check runs, keep this client's heartbeat
  // and give up as soon as the core itself is gone.
  constexpr std::int64_t kAliveCheck_ns = 10'000'000;
  std::int64_t next_alive_check = monotonic_ns() + kAliveCheck_ns;
  for (;;) {
    // Every client reads every reply; only one with this connection's token and this
    // command's sequence is this client's.
    ReplyRecord records[16];
    std::uint64_t lost = 0;
    while (const std::size_t n = core_->replies.read(reply_cursor_, records, 16, lost)) {
      for (std::size_t i = 0; i < n; ++i)
        if (records[i].token == token_ && records[i].reply.sequence == command.sequence)
          return records[i].reply;
    }
    const std::int64_t now = monotonic_ns();
    if (now > deadline) {
      throw ProtocolError("no reply to '" + std::string(command_name(command.kind)) + "' within " +
                          std::to_string(timeout.count()) +
                          " ms: " + (core_alive() ? "the core is stalled" : "core lost"));
    }
    if (now > next_alive_check) {
      if (!core_alive()) {
        throw ProtocolError("core lost while waiting for the reply to '" +
                            std::string(command_name(command.kind)) + "'");
      }
      heartbeat();
      next_alive_check = now + kAliveCheck_ns;
    }
    pause_us(20);
  }
}

CommandReply CoreClient::call(CommandKind kind) { return send(Command::make(kind)); }

CommandReply CoreClient::enable() { return call(CommandKind::enable); }
CommandReply CoreClient::disable() { return call(CommandKind::disable); }
CommandReply CoreClient::reset() { return call(CommandKind::reset); }
CommandReply CoreClient::start_program() { return call(CommandKind::program_start); }
CommandReply CoreClient::pause_program() { return call(CommandKind::program_pause); }
CommandReply CoreClient::resume_program() { return call(CommandKind::program_resume); }
CommandReply CoreClient::stop_program() { return call(CommandKind::program_stop); }
CommandReply CoreClient::ping() { return call(CommandKind::ping); }
CommandReply CoreClient::home() { return call(CommandKind::home); }
CommandReply CoreClient::set_work_offset(int system, const Pose& offset) {
  return send(Command::set_work_offset(system, offset));
}
CommandReply CoreClient::select_work_offset(int system) {
  return send(Command::select_work_offset(system));
}

void CoreClient::request_estop() noexcept {
  command_->client.estop_requests.fetch_add(1, std::memory_order_acq_rel);
}

CommandReply CoreClient::estop() {
  request_estop();
  if (holds_channel_ || take_channel()) return call(CommandKind::estop);
  return local_reply(true, "e-stop requested (the command channel is held by pid " +
                               std::to_string(holder_pid()) + ")");
}

CommandReply CoreClient::select_strategy(Strategy strategy, double preload_N) {
  return send(Command::select_strategy(strategy, preload_N));
}

CommandReply CoreClient::move_to(const Pose& target, double duration_s, Profile profile) {
  return send(Command::move(target, duration_s, profile));
}

CommandReply CoreClient::send_program(std::span<const Segment> segments) {
  CommandReply r = call(CommandKind::program_begin);
  if (!r.accepted) return r;
  r = send_segments(segments);
  if (!r.accepted) return r;
  return send(Command::program_commit(false));
}

CommandReply CoreClient::send_segments(std::span<const Segment> segments) {
  if (segments.empty()) return local_reply(true, "no segments to send");
  // The first one through send(): it takes the channel and checks the core is there.
  CommandReply last = send(Command::program_segment(segments[0]));
  if (!last.accepted) return last;
  // The rest in flight together; replies come back in order, one tick after their command.
  constexpr std::size_t kInFlight = kCommandRingSize / 2;
  std::deque<std::uint32_t> in_flight;  // sequences pushed, not yet answered, in order
  std::size_t pushed = 1;
  std::size_t answered = 1;
  std::int64_t deadline = 0;
  auto renew_deadline = [&] {
    deadline = monotonic_ns() + std::chrono::nanoseconds(kReplyTimeout).count();
  };
  renew_deadline();
  while (answered < segments.size()) {
    while (pushed < segments.size() && pushed - answered < kInFlight) {
      Command c = Command::program_segment(segments[pushed]);
      program_motion_s_ += c.segment.duration;
      c.sequence = next_sequence();
      c.checksum = command_checksum(c);
      if (!command_->commands.push(c)) {
        program_motion_s_ -= c.segment.duration;
        break;
      }
      in_flight.push_back(c.sequence);
      ++pushed;
    }
    ReplyRecord records[16];
    std::uint64_t lost = 0;
    while (const std::size_t n = core_->replies.read(reply_cursor_, records, 16, lost)) {
      for (std::size_t i = 0; i < n; ++i) {
        if (records[i].token != token_ || in_flight.empty() ||
            records[i].reply.sequence != in_flight.front())
          continue;
        in_flight.pop_front();
        last = records[i].reply;
        ++answered;
        renew_deadline();
        if (!last.accepted) return last;  // the core changes nothing for the ones after it
      }
    }
    if (lost > 0) throw ProtocolError("replies to program segments were lost: send it again");
    if (monotonic_ns() > deadline) {
      throw ProtocolError(std::string("no reply to a program segment within ") +
                          std::to_string(kReplyTimeout.count()) +
                          " ms: " + (core_alive() ? "the core is stalled" : "core lost"));
    }
    heartbeat();
    pause_us(20);
  }
  return last;
}

CommandReply CoreClient::set_single_block(bool on) { return send(Command::single_block(on)); }

CommandReply CoreClient::set_feed_override(double ratio) {
  return send(Command::feed_override(ratio));
}

CommandReply CoreClient::jog(const PoseRate& velocity, double lease_s) {
  return send(Command::jog(velocity, lease_s));
}

CommandReply CoreClient::set_gains(const std::array<double, 3>& kp,
                                   const std::array<double, 3>& kd) {
  return send(Command::set_gains(kp, kd));
}

TelemetryRead CoreClient::read_telemetry(std::span<TelemetrySample> out) {
  TelemetryRead r;
  r.count = core_->telemetry.read(telemetry_cursor_, out.data(), out.size(), r.dropped);
  dropped_total_ += r.dropped;
  return r;
}

void CoreClient::skip_telemetry() { telemetry_cursor_ = core_->telemetry.published(); }

}  // namespace archi
