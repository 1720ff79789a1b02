#pragma once
// archi-rtcore's command line (Boost.Program_options) and where its configuration comes from.
#include <filesystem>
#include <optional>
#include <string>

#include "archi/config/machine_config.hpp"
#include "archi/model/pose.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "realtime.hpp"

namespace archi {

struct CoreOptions {
  std::optional<std::filesystem::path>
      config;  ///< --config; none: search (archi::find_machine_config)
  std::string shm_name = "archi";
  RealtimeRequest realtime;
  std::string plant = "sim";
  double duration = 0.0;  ///< s; 0 runs until SIGINT or SIGTERM
  std::optional<std::filesystem::path> stats_json;
  Pose start_pose = kPaperMoveStart;  ///< simulated plant: where it starts
  /// --stall-limit-ms: s between two ticks beyond which a loop with the drives on latches
  /// "loop stalled"; none: the plant's default. The simulated plant waits for the loop (its
  /// time is the tick count), so a stall cannot let it run away: there the supervision is off
  /// unless asked for. Drives keep CoreSettings' default.
  std::optional<double> stall_limit;
  /// --state-dir: where the work offsets are kept (work_offset_store.hpp). Default:
  /// /var/lib/archi where it exists (the package makes it), else $XDG_STATE_HOME/archi
  /// (~/.local/state/archi) for a core run from a build tree.
  std::filesystem::path state_dir;
};

/// The state directory when --state-dir is not given (see CoreOptions::state_dir).
std::filesystem::path default_state_dir();

/// Parses argv. Returns nothing after printing --help. Throws std::invalid_argument with a
/// message for the operator on a bad option.
std::optional<CoreOptions> parse_options(int argc, char** argv);

}  // namespace archi
