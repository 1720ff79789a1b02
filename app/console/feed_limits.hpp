#pragma once
// What bounds a fastest move's feed along its path (FeedPlan::points[i].limit), as the Move
// tab says it ("bound by the drive force over 62 % of the path, the drive speed 30 %") and the
// mechanism view colours it: the
// grid interval from point i to i + 1 counts for point i's limit, and the grid is even in s,
// so a share of intervals is a share of the path.
#include <QString>
#include <array>
#include <cstddef>
#include <vector>

#include "archi/trajectory/feed_constraints.hpp"
#include "archi/trajectory/time_optimal_feed.hpp"

namespace archi::console {

/// none, drive_force, drive_speed, feed_change, programmed_feed (FeedLimit's values).
inline constexpr std::size_t kFeedLimits = 5;
static_assert(static_cast<std::size_t>(FeedLimit::programmed_feed) + 1 == kFeedLimits);

/// "drive force", "drive speed", "drive force under a feed change" (the force a pause, an
/// override or a stop ramp would need there), "nothing": the verdict's and the legend's words.
QString feed_limit_name(FeedLimit limit);

/// Consecutive path points bound by the same limit: points [first, last] (the run's last
/// point is the next run's first, so that the runs join on the drawing).
struct LimitRun {
  FeedLimit limit = FeedLimit::none;
  std::size_t first = 0, last = 0;
};
std::vector<LimitRun> limit_runs(const std::vector<FeedLimit>& per_point);

/// The limit of each grid point of `plan`.
std::vector<FeedLimit> point_limits(const FeedPlan& plan);

/// The fraction of the path (0…1) bound by each limit, indexed by FeedLimit.
std::array<double, kFeedLimits> limit_shares(const std::vector<FeedLimit>& per_point);

/// "bound by the drive force over 62 % of the path, the drive speed 30 %, the drive force under
/// a feed change 5 %": the shares from 0.5 % up, largest first.
QString describe_limit_shares(const std::vector<FeedLimit>& per_point);
/// The same from the shares themselves (indexed by FeedLimit, summing to 1).
QString describe_limit_shares(const std::array<double, kFeedLimits>& shares);

}  // namespace archi::console
