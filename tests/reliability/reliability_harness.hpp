#pragma once
// What the fault-matrix tests share on top of tests/rtcore/process_harness.hpp (poses,
// telemetry collection, waits on a condition): a scripted client in a forked child (so that
// it can be killed like a console), the raw command channel (records written straight into
// the ring) and a temporary machine configuration file.
#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "archi/protocol/core_connection.hpp"
#include "process_harness.hpp"

namespace archi::test {

using namespace std::chrono_literals;

inline double seconds_between(std::int64_t from_ns, std::int64_t to_ns) {
  return static_cast<double>(to_ns - from_ns) * 1e-9;
}

/// The first sample at or after `from_ns` where the nacelle is at rest in state `state`
/// (after having left the motion), or nothing.
inline std::optional<TelemetrySample> first_rest(const std::vector<TelemetrySample>& samples,
                                                 std::int64_t from_ns, CoreState state) {
  for (const auto& s : samples)
    if (s.time_ns >= from_ns && s.state == state && speed(s) < 0.005 &&
        std::abs(s.measured_velocity[2]) < 0.05)
      return s;
  return std::nullopt;
}

/// A client in a child process running `script` with its own CoreClient, then calling `keep`
/// every 10 ms (renewing a jog, heartbeating) until killed. The parent waits for the script's
/// end through a pipe.
class ForkedClient {
 public:
  ForkedClient(const std::string& shm, const std::function<bool(CoreClient&)>& script,
               const std::function<void(CoreClient&)>& keep) {
    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ == 0) {
      close(fds[0]);
      char ok = 'n';
      try {
        CoreClient c = CoreClient::connect(shm);
        ok = script(c) ? 'y' : 'n';
        if (write(fds[1], &ok, 1) != 1) _exit(3);
        for (;;) {
          keep(c);
          std::this_thread::sleep_for(10ms);
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "forked client: %s\n", e.what());
        if (write(fds[1], &ok, 1) != 1) _exit(3);
      }
      _exit(2);
    }
    close(fds[1]);
    char ok = 'n';
    script_ok_ = read(fds[0], &ok, 1) == 1 && ok == 'y';
    close(fds[0]);
  }
  ~ForkedClient() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  bool script_ok() const { return script_ok_; }
  /// SIGKILL; returns the CLOCK_MONOTONIC instant of the kill.
  std::int64_t kill() {
    ::kill(pid_, SIGKILL);
    const std::int64_t t = monotonic_ns();
    waitpid(pid_, nullptr, 0);
    reaped_ = true;
    return t;
  }

 private:
  pid_t pid_ = -1;
  bool script_ok_ = false;
  bool reaped_ = false;
};

/// The command channel driven by hand: records pushed raw into the ring, replies read raw
/// (those tagged with this connection's token).
class RawChannel {
 public:
  explicit RawChannel(const std::string& shm, std::uint32_t version = kProtocolVersion)
      : connection_(CoreConnection::open(shm)), command_(connection_->command()) {
    command_.client.hello_version.store(version);
    beat();
    command_.client.pid.store(getpid());
    command_.client.token.store(connection_->token());
    cursor_ = core().replies.published();
    // Served once the core has dropped what a previous holder queued.
    const auto end = std::chrono::steady_clock::now() + 1s;
    while (core().header.holder_token.load() != connection_->token() &&
           std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(100us);
  }
  ~RawChannel() { command_.client.token.store(0); }
  void beat() { command_.client.heartbeat.fetch_add(1); }
  const CoreArea& core() const { return connection_->core(); }
  CommandArea& command() { return command_; }

  /// Pushes `c` as is (no sequence or checksum filled in) and waits for the reply to `c.sequence`.
  std::optional<CommandReply> send_raw(const Command& c, std::chrono::milliseconds limit = 1000ms) {
    beat();
    if (!command_.commands.push(c)) return std::nullopt;
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
      ReplyRecord r;
      std::uint64_t lost = 0;
      while (core().replies.read(cursor_, &r, 1, lost) == 1)
        if (r.token == connection_->token() && r.reply.sequence == c.sequence) return r.reply;
      beat();
      std::this_thread::sleep_for(1ms);
    }
    return std::nullopt;
  }
  /// Fills in a fresh sequence number and a correct checksum, then sends.
  std::optional<CommandReply> send(Command c) {
    c.sequence = next();
    c.checksum = command_checksum(c);
    return send_raw(c);
  }
  std::uint32_t next() { return ++sequence_; }

 private:
  std::unique_ptr<CoreConnection> connection_;
  CommandArea& command_;
  std::uint64_t cursor_ = 0;
  std::uint32_t sequence_ = 100000;
};

/// The machine configuration in the source tree, the one the packages install.
inline std::string default_config() { return ARCHI_SOURCE_DIR "/resources/archi.toml"; }

/// A machine configuration file in /tmp, removed with the object.
class TempConfig : public TempFile {
 public:
  explicit TempConfig(const std::string& toml) : TempFile(toml, ".toml") {}
};

}  // namespace archi::test
