#pragma once
// A program checked from a start pose as the core will check it, in two forms:
//   * plan_and_check: planned whole, every segment kept (the comparison simulates them);
//   * check_program: what the Program tab shows and runs, in memory bounded whatever the
//     program's length. It is given the program's text (program_text.hpp), never its parsed
//     blocks: they are parsed line by line as the planner reads them. At the programmed feed it
//     is planned in windows (plan_in_windows.hpp) once through to its end before anything
//     moves, keeping only summaries: its segment count, time and end, the plan check's verdict
//     and peaks, the backplot's pieces (backplot_path.hpp), the feed along the path reduced to
//     columns (feed_along_path.hpp) and the kMostNearStretches stretches where it passes
//     nearest a workspace limit; it is planned again in windows on a thread while it runs
//     (planned_segments.hpp), as archi-ctl run does. At the time-optimal feed, which plans each
//     run between two stops as one, it is parsed and planned whole for the check and its
//     segments are kept to run (as archi-ctl run does too), with the same summaries.
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/program/fastest_program.hpp"
#include "archi/program/parse_program.hpp"
#include "archi/protocol/program_feed.hpp"
#include "archi/protocol/work_offsets.hpp"
#include "archi/trajectory/segment.hpp"
#include "feed_along_path.hpp"
#include "mechanism_view.hpp"
#include "path_margins.hpp"
#include "program_feed_limits.hpp"
#include "program_text.hpp"

namespace archi::console {

/// A program planned whole from a start pose and checked as the core will check it.
struct ProgramCheck {
  bool ok = false;
  ProgramError error;             ///< when not ok: where and why
  std::vector<Segment> segments;  ///< planned (also when the check refused them)
  std::vector<bool> rapid;        ///< per segment: from a G0 line
  double duration_s = 0.0;
  PlanVerdict verdict;
  bool time_optimal = false;      ///< planned at the time-optimal feed
  std::vector<FeedRun> runs;      ///< then: the feed plans it was made from
  FeedAlongPath feed;             ///< programmed and planned feed along the path (describe_feed)
  ProgramFeedLimits limits;       ///< time-optimal: what binds along the path (describe_feed)
  std::vector<NearStretch> near;  ///< where the path passes within the workspace margin (likewise)
};

/// Plans (with the configuration's [motion] path settings, at the time-optimal feed where its
/// feed_planning says so, in the work coordinates of `offsets`) and checks (its machine,
/// strategy and preload); pure, safe on any thread.
/// `cancelled` (may be empty) is asked during the check; true ends it (the result is then not
/// ok).
ProgramCheck plan_and_check(const Program& program, const Pose& start, const MachineConfig& config,
                            const WorkOffsets& offsets = {},
                            const std::function<bool()>& cancelled = {});

/// The same from 1-based `line` on (run_from_line.hpp: a rapid approach from `start`, then that
/// line and the rest); 0: the whole program. With `drawn`, also what the Program tab draws of
/// it: the feed along its path, at the time-optimal feed what bounds it where, and where the
/// path passes within the configuration's margin of a workspace limit.
ProgramCheck check_from_line(const Program& program, int line, const Pose& start,
                             const MachineConfig& config, const WorkOffsets& offsets, bool drawn,
                             const std::function<bool()>& cancelled = {});

/// A program checked for the Program tab, in memory bounded whatever its length (but for the
/// segments kept to run at the time-optimal feed).
struct CheckedProgram {
  bool ok = false;
  ProgramError error;        ///< when not ok: where and why
  std::size_t segments = 0;  ///< planned
  double duration_s = 0.0;
  Pose end = Pose::Zero();
  PlanVerdict verdict;
  bool time_optimal = false;
  Backplot backplot;  ///< its pieces, the refusal, what bounds the feed, where it is near a limit
  FeedAlongPath feed;
  /// The segments to run, made anew for each run on the thread that sends them (from a line,
  /// the earlier lines are planned first); null where the program could not be planned again.
  std::function<std::unique_ptr<SegmentSource>()> to_run;
};

/// Checks the program `text` from `line` (0: all of it) as the Program tab shows and runs it;
/// pure, safe on any thread. `cancelled` (may be empty) is asked as it goes; true ends it (not
/// ok).
CheckedProgram check_program(std::shared_ptr<const ProgramText> text, int line, const Pose& start,
                             const MachineConfig& config, const WorkOffsets& offsets,
                             const std::function<bool()>& cancelled = {});

}  // namespace archi::console
