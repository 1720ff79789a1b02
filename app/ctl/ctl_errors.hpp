#pragma once
// archi-ctl's exit statuses and the two errors that end a command early.
#include <stdexcept>

namespace archi::ctl {

constexpr int kRefused = 1;        ///< refused by the core, fault or timeout
constexpr int kUsage = 2;          ///< bad command line
constexpr int kCoreLost = 3;       ///< no core, or the core went away
constexpr int kInterrupted = 130;  ///< Ctrl-C (128 + SIGINT), the machine brought to rest

/// The command line is wrong: reported with the usage text, exit 2.
struct Usage : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// The core went away: reported as such, exit 3.
struct CoreLost : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace archi::ctl
