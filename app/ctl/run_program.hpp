#pragma once
// archi-ctl run: load, check and run a G-code program, following it to its end.
//
// The program is parsed and planned here from the core's setpoint (from a chosen line: the
// approach and the rest, run_from_line.hpp), loaded and checked by the core, then started at
// the feed override asked for (100 % by default). Unless told not to wait, it is followed to
// its end: on a terminal one line rewritten in place (line, segment, part of the program's
// time, elapsed time), elsewhere a line at the start and one at the end. Ctrl-C stops the
// program along its path and waits for rest (exit 130): it never leaves the machine moving.
#include <filesystem>
#include <optional>

#include "archi/config/machine_config.hpp"
#include "archi/protocol/client.hpp"

namespace archi::ctl {

struct RunRequest {
  std::filesystem::path file;
  double feed_override = 1.0;  ///< ratio, within what the core accepts ([0, 1])
  std::optional<int> from_line;
  bool wait = true;  ///< false: return once started, the core runs the program to its end
  /// The machine configuration: [motion] for how feed moves are joined, the machine's limits
  /// the blended feed is planned within (plan_within_limits.hpp).
  MachineConfig config;
};

/// Exit status: 0 at the program's end (or started, without waiting), kRefused with the
/// line and the reason, kInterrupted after Ctrl-C at rest; throws CoreLost.
int run_program(CoreClient& core, const RunRequest& request);

}  // namespace archi::ctl
