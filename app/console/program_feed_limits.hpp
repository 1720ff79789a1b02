#pragma once
// What bounds the feed along a program planned at the time-optimal feed, for the backplot and
// the Program tab's words ("bound by the drive force over 40 % of the path, …"): the plans
// fastest_program() made the motion from (FastestProgram::runs), their grid points placed on
// the path. A run's grid is even in s, not in length, so shares are weighted by the length of
// C's path between grid points.
#include <array>
#include <span>
#include <vector>

#include "archi/program/fastest_program.hpp"
#include "archi/program/parse_program.hpp"
#include "feed_limits.hpp"

namespace archi::console {

/// The grid points of every run's plan in path order, with what binds at each.
struct ProgramFeedLimits {
  std::vector<Pose> path;         ///< C and θ at each grid point
  std::vector<FeedLimit> limits;  ///< per point; the stretch to the next point counts for it
  std::vector<bool> rapid;        ///< per point: on a G0 line (the backplot draws it dashed)
  bool empty() const { return path.empty(); }
};

/// The points of `runs` (FastestProgram::runs of `program`) on the path.
ProgramFeedLimits program_feed_limits(const Program& program, std::span<const FeedRun> runs);

/// The fraction of the path's length in x, y (0…1) bound by each limit, indexed by FeedLimit.
std::array<double, kFeedLimits> length_limit_shares(const ProgramFeedLimits& limits);

}  // namespace archi::console
