#pragma once
// Real archi-rtcore and archi-ctl processes for the tests: started with posix_spawn, their
// output in a file, each on its own shared-memory segment ("archi-test-<pid>-<n>").
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "archi/protocol/client.hpp"
#include "archi/protocol/layout.hpp"

extern char** environ;

namespace archi::test {

inline std::string binary(const std::string& name) { return std::string(ARCHI_BINARY_DIR) + "/bin/" + name; }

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

/// archi-rtcore with the simulated plant on `shm`. Real-time is tried; the core falls back
/// (and says so) where it is refused.
inline std::unique_ptr<Process> start_core(const std::string& shm, std::vector<std::string> extra = {}) {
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

inline bool segment_exists(const std::string& shm) { return access(("/dev/shm/" + shm).c_str(), F_OK) == 0; }

}  // namespace archi::test
