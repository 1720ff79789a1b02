#include "client_watch.hpp"

namespace archi {

namespace {

bool in_motion(CoreState state) {
  return state == CoreState::jogging || state == CoreState::moving;
}

}  // namespace

ClientWatch::ClientWatch(SharedAreas shared, LogRing& log, double console_timeout)
    : shared_(shared),
      log_(log),
      console_timeout_(console_timeout),
      estop_seen_(shared.command.client.estop_requests.load(std::memory_order_acquire)) {}

ClientWatch::Findings ClientWatch::watch(std::int64_t now_ns, CoreState state) {
  Findings found;
  ClientSlot& client = shared_.command.client;
  const std::uint64_t token = client.token.load(std::memory_order_acquire);
  const std::uint64_t beat = client.heartbeat.load(std::memory_order_acquire);
  if (token != token_) {
    const std::int32_t previous = pid_;
    const bool had_holder = token_ != 0;
    const std::int32_t pid = shared_.core.connections.pid_of(token);  // 0: no such connection
    const bool handed_over = client.handover.load(std::memory_order_acquire) != 0;
    // What the previous holder queued is not the new holder's: dropped, then the new holder
    // is told it is served (it sends nothing before).
    shared_.command.commands.discard();
    shared_.core.header.holder_token.store(token, std::memory_order_release);
    MessageText t;
    if (token == 0)
      t << "client pid " << previous
        << (handed_over ? " handed the motion over and detached" : " detached");
    else if (pid == 0)
      t << "a client with no open connection (pid " << client.pid.load(std::memory_order_relaxed)
        << " by its own word) holds the command channel";
    else
      t << "client pid " << pid << " holds the command channel";
    log_.post(t.view(), now_ns);
    token_ = token;
    pid_ = pid;
    version_ = kProtocolVersion;
    beat_ = beat;
    beat_changed_ns_ = now_ns;
    lost_reported_ = false;
    found.changed = true;
    // The commanding client went (cleanly or replaced after dying) while the machine moves:
    // nobody watches that motion any more, unless it was explicitly handed over.
    if (had_holder && in_motion(state) && !(token == 0 && handed_over)) {
      lost_reported_ = true;
      found.lost = true;
      found.why << "console lost: client pid " << previous << " released the command channel while "
                << state_name(state) << " without handing the motion over";
      log_.post(found.why.view(), now_ns);
    }
  }
  if (token_ == 0) return found;
  const std::uint32_t version = client.hello_version.load(std::memory_order_acquire);
  if (version != version_) {
    version_ = version;
    if (version != kProtocolVersion) {
      rejected_version_ = version;
      MessageText t;
      t << "client pid " << pid_ << " announced protocol version " << version
        << ", this core speaks " << kProtocolVersion << ": its commands are rejected";
      log_.post(t.view(), now_ns);
    }
    found.changed = true;
  }
  // The heartbeat is judged on this core's clock: when the holder's counter last changed.
  if (beat != beat_) {
    beat_ = beat;
    beat_changed_ns_ = now_ns;
  }
  const double age = static_cast<double>(now_ns - beat_changed_ns_) * 1e-9;
  if (age <= console_timeout_) {
    lost_reported_ = false;
    return found;
  }
  if (lost_reported_ || !in_motion(state)) return found;
  lost_reported_ = true;
  found.lost = true;
  found.why << "console lost: no heartbeat from client pid " << pid_ << " for ";
  found.why.fixed(age * 1000.0, 0) << " ms while " << state_name(state);
  log_.post(found.why.view(), now_ns);
  return found;
}

bool ClientWatch::estop_requested(std::int64_t now_ns) {
  const std::uint64_t requests =
      shared_.command.client.estop_requests.load(std::memory_order_acquire);
  if (requests == estop_seen_) return false;
  estop_seen_ = requests;
  log_.post("e-stop requested", now_ns);
  return true;
}

}  // namespace archi
