#pragma once
// The simulated Comedi board's control and state files (rtcore/comedi/sim_board.hpp), for the
// tests that start cores on --plant comedi-sim: faults injected, the true carriages read back.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

namespace archi::test {

/// What the simulated board last wrote to its state file.
struct BoardState {
  std::uint64_t board_tick = 0, applied_tick = 0;
  int enable = -1, chain = -1;
  std::array<double, 4> q{}, force_peak{};
  int spindle = -1;  ///< the spindle output line
};

/// A simulated board's control and state files, named to it through the environment of the
/// cores this test starts.
class SimBoard {
 public:
  SimBoard() {
    static int n = 0;
    const std::string base =
        "/tmp/archi-simboard-" + std::to_string(getpid()) + "-" + std::to_string(++n);
    control_ = base + ".control";
    state_ = base + ".state";
    std::ofstream(control_).flush();
    std::remove(state_.c_str());
    ::setenv("ARCHI_SIM_BOARD_CONTROL", control_.c_str(), 1);
    ::setenv("ARCHI_SIM_BOARD_STATE", state_.c_str(), 1);
  }
  ~SimBoard() {
    ::unsetenv("ARCHI_SIM_BOARD_CONTROL");
    ::unsetenv("ARCHI_SIM_BOARD_STATE");
    std::remove(control_.c_str());
    std::remove(state_.c_str());
  }
  /// Replaces the control file's content in place: one pwrite of a fixed length (the board
  /// keeps the file open, so it must stay the same file).
  void inject(const std::string& text) {
    std::string padded = text;
    padded.resize(256, ' ');
    padded.back() = '\n';
    const int fd = ::open(control_.c_str(), O_WRONLY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::pwrite(fd, padded.data(), padded.size(), 0), static_cast<ssize_t>(padded.size()));
    ::close(fd);
  }
  BoardState state() const {
    std::ifstream in(state_);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    BoardState s;
    unsigned long long bt = 0, at = 0;
    std::sscanf(text.c_str(),
                "board_tick=%llu applied_tick=%llu enable=%d chain=%d q=%lf,%lf,%lf,%lf "
                "fpk=%lf,%lf,%lf,%lf spindle=%d",
                &bt, &at, &s.enable, &s.chain, &s.q[0], &s.q[1], &s.q[2], &s.q[3], &s.force_peak[0],
                &s.force_peak[1], &s.force_peak[2], &s.force_peak[3], &s.spindle);
    s.board_tick = bt;
    s.applied_tick = at;
    return s;
  }

 private:
  std::string control_, state_;
};

}  // namespace archi::test
