#pragma once
// Real archi-rtcore and archi-ctl processes for the tests: started with posix_spawn, their
// output in a file, each on its own shared-memory segment ("archi-test-<pid>-<n>"); the
// paper's poses; telemetry collection and waits on a condition (never on a fixed time).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <future>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "archi/protocol/client.hpp"
#include "archi/protocol/layout.hpp"
#include "archi/trajectory/paper_move.hpp"

extern char** environ;

namespace archi::test {

using namespace std::chrono_literals;

/// The paper's move: from (0.95 m, -0.5 m, 90°) to (1.35 m, -0.65 m, 0°).
inline const Pose kStart = kPaperMoveStart;
inline const Pose kEnd = kPaperMoveEnd;

/// Nacelle speed in the plane (m/s).
inline double speed(const TelemetrySample& s) {
  return std::hypot(s.measured_velocity[0], s.measured_velocity[1]);
}
inline double speed(const StatusSnapshot& s) { return std::hypot(s.velocity[0], s.velocity[1]); }

/// Reads telemetry every 10 ms (keeping this client's heartbeat) until `done` holds for a
/// sample (the last one returned) or `limit` has passed.
inline std::vector<TelemetrySample> collect(
    CoreClient& core, std::chrono::milliseconds limit,
    const std::function<bool(const TelemetrySample&)>& done = {}) {
  std::vector<TelemetrySample> all;
  std::vector<TelemetrySample> batch(kTelemetryRingSize);
  const auto end = std::chrono::steady_clock::now() + limit;
  bool finished = false;
  while (!finished && std::chrono::steady_clock::now() < end) {
    core.heartbeat();
    const TelemetryRead r = core.read_telemetry(batch);
    for (std::size_t i = 0; i < r.count && !finished; ++i) {
      all.push_back(batch[i]);
      if (done && done(batch[i])) finished = true;
    }
    if (!finished) std::this_thread::sleep_for(10ms);
  }
  return all;
}

/// Telemetry from now until the machine is at rest again after a motion (at most `limit`),
/// while `action` (starting the motion) runs on another thread.
template <typename Action>
std::vector<TelemetrySample> record_motion(CoreClient& watcher, std::chrono::milliseconds limit,
                                           Action action) {
  watcher.skip_telemetry();
  bool moved = false;
  auto done = std::async(std::launch::async, action);
  auto samples = collect(watcher, limit, [&](const TelemetrySample& s) {
    moved |= s.state == CoreState::moving;
    return moved && s.state == CoreState::enabled;
  });
  done.get();
  return samples;
}

/// Waits `time`, keeping this client's heartbeat (every 10 ms): for a test whose stimulus is
/// a duration (a core frozen, telemetry left unread), not for synchronisation.
inline void idle(CoreClient& core, std::chrono::milliseconds time) {
  const auto end = std::chrono::steady_clock::now() + time;
  while (std::chrono::steady_clock::now() < end) {
    core.heartbeat();
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
        10ms, end - std::chrono::steady_clock::now()));
  }
}

/// Polls `pred` every 2 ms, calling `meanwhile` before each poll (a heartbeat), until it
/// holds or `limit` passes; true if it held.
inline bool wait_until(std::chrono::milliseconds limit, const std::function<bool()>& pred,
                       const std::function<void()>& meanwhile = {}) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (meanwhile) meanwhile();
    if (pred()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return pred();
}

/// Waits (polling the status, keeping the heartbeat) until `pred` holds or `limit` passes;
/// true if it held.
inline bool wait_status(CoreClient& core, std::chrono::milliseconds limit,
                        const std::function<bool(const StatusSnapshot&)>& pred) {
  return wait_until(
      limit, [&] { return pred(core.status()); }, [&] { core.heartbeat(); });
}

/// Enabled, drives on, at rest (within the velocity estimate's noise), as the core's
/// published status shows it (republished every 10 ms).
inline bool holding(const StatusSnapshot& s) {
  return s.state == CoreState::enabled && s.drives_enabled && speed(s) < 0.005 &&
         std::abs(s.velocity[2]) < 0.05;
}

/// Waits until the core has published its status at least twice after tick `after` (its
/// tick counter, every 10 ms): whatever a command did to it shows there by then.
inline bool status_republished(CoreClient& core, std::uint64_t after,
                               std::chrono::milliseconds limit = 2s) {
  return wait_status(core, limit, [&](const StatusSnapshot& s) { return s.tick >= after + 40; });
}

inline std::string binary(const std::string& name) {
  return std::string(ARCHI_BINARY_DIR "/bin/") + name;
}

inline std::string unique_shm_name() {
  static int n = 0;
  return "archi-test-" + std::to_string(getpid()) + "-" + std::to_string(++n);
}

class Process {
 public:
  Process(const std::string& program, const std::vector<std::string>& args) {
    static int n = 0;
    log_ = "/tmp/archi-test-" + std::to_string(getpid()) + "-proc-" + std::to_string(++n) + ".log";
    std::vector<std::string> all{program};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    const int err = posix_spawn(&pid_, program.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (err != 0) throw std::runtime_error("cannot start " + program);
  }
  /// SIGTERM (a core then stops and removes its segment), SIGKILL if that takes over 3 s.
  ~Process() {
    if (running()) {
      ::kill(pid_, SIGTERM);
      if (!wait(std::chrono::seconds(3))) {
        ::kill(pid_, SIGKILL);
        wait(std::chrono::seconds(5));
      }
    }
    std::remove(log_.c_str());
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  bool running() const { return !status_; }
  void kill(int signal) { ::kill(pid_, signal); }

  /// Exit code (128 + signal for a signal), or nothing if still running after `timeout`.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!status_) {
      int st = 0;
      const pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        break;
      }
      if (std::chrono::steady_clock::now() > end) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return status_;
  }

  std::string output() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  pid_t pid_ = -1;
  std::string log_;
  std::optional<int> status_;
};

/// A file in /tmp with `text`, removed with the object (a program, a configuration).
class TempFile {
 public:
  TempFile(const std::string& text, const std::string& extension)
      : path_("/tmp/archi-test-" + std::to_string(getpid()) + "-" + std::to_string(++count_) +
              extension) {
    std::ofstream(path_) << text;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  static inline int count_ = 0;
  std::string path_;
};

/// archi-rtcore with the simulated plant on `shm`. Real-time is tried; the core falls back
/// (and says so) where it is refused.
inline std::unique_ptr<Process> start_core(const std::string& shm,
                                           std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"--plant", "sim", "--shm-name", shm};
  args.insert(args.end(), extra.begin(), extra.end());
  return std::make_unique<Process>(binary("archi-rtcore"), args);
}

/// Connects once the core has come up (at most 5 s).
inline CoreClient connect_when_up(const std::string& shm) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  for (;;) {
    try {
      return CoreClient::connect(shm);
    } catch (const ProtocolError&) {
      if (std::chrono::steady_clock::now() > end) throw;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
}

/// Runs archi-ctl to completion (at most 30 s): exit code and output.
inline std::pair<int, std::string> ctl(const std::string& shm, std::vector<std::string> args) {
  args.insert(args.begin(), {"--shm-name", shm});
  Process p(binary("archi-ctl"), args);
  const std::optional<int> rc = p.wait(std::chrono::seconds(30));
  return {rc.value_or(-1), p.output()};
}

inline bool segment_exists(const std::string& shm) {
  return access(("/dev/shm/" + shm).c_str(), F_OK) == 0;
}

}  // namespace archi::test
