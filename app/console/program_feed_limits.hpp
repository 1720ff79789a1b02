#pragma once
// What bounds the feed along a program planned at the time-optimal feed, for the backplot and
// the Program tab's words ("bound by the drive force over 40 % of the path, …").
// fastest_program() returns the motion but not its feed plans, so they are planned again here
// as it plans them (program/fastest_program.cpp: the runs between stops, each line's F or the
// rapid speed as its cap, lowered near lower caps within the smoothing time, one
// plan_time_optimal_chain() per run) within the force headroom it settled on: the same plans,
// once more, on the planning thread. A run's grid is even in s, not in length, so shares are
// weighted by the length of C's path between grid points.
#include <array>
#include <vector>

#include "archi/config/control_settings.hpp"
#include "archi/model/machine.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/trajectory/time_optimal_feed.hpp"
#include "feed_limits.hpp"

namespace archi::console {

/// The grid points of every run's plan in path order, with what binds at each.
struct ProgramFeedLimits {
  std::vector<Pose> path;         ///< C and θ at each grid point
  std::vector<FeedLimit> limits;  ///< per point; the stretch to the next point counts for it
  std::vector<bool> rapid;        ///< per point: on a G0 line (the backplot draws it dashed)
  std::vector<FeedPlan> plans;    ///< one per run, in order
  bool empty() const { return path.empty(); }
};

/// The feed plans of `program` from `start` as fastest_program() plans them within
/// `force_headroom` (its FastestProgram::force_headroom). Throws FeedPlanError where a run
/// cannot be planned (fastest_program() has then refused it already).
ProgramFeedLimits program_feed_limits(const Program& program, const Pose& start,
                                      const ProgramPlanning& planning, const Machine& machine,
                                      const ControlSettings& control, double force_headroom);

/// The fraction of the path's length in x, y (0…1) bound by each limit, indexed by FeedLimit.
std::array<double, kFeedLimits> length_limit_shares(const ProgramFeedLimits& limits);

}  // namespace archi::console
