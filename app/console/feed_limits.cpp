#include "feed_limits.hpp"

#include <QStringList>
#include <algorithm>
#include <cmath>

namespace archi::console {

QString feed_limit_name(FeedLimit limit) {
  switch (limit) {
    case FeedLimit::drive_force:
      return "drive force";
    case FeedLimit::drive_speed:
      return "drive speed";
    case FeedLimit::feed_change:
      return "drive force under a feed change";
    case FeedLimit::programmed_feed:
      return "programmed feed";
    case FeedLimit::none:
      break;
  }
  return "nothing";
}

std::vector<LimitRun> limit_runs(const std::vector<FeedLimit>& per_point) {
  std::vector<LimitRun> runs;
  if (per_point.size() < 2) return runs;
  // The last point ends the path: its limit (at rest) bounds no interval.
  for (std::size_t i = 0; i + 1 < per_point.size(); ++i) {
    if (runs.empty() || runs.back().limit != per_point[i])
      runs.push_back({per_point[i], i, i + 1});
    else
      runs.back().last = i + 1;
  }
  return runs;
}

std::vector<FeedLimit> point_limits(const FeedPlan& plan) {
  std::vector<FeedLimit> limits;
  limits.reserve(plan.points.size());
  for (const FeedSample& p : plan.points) limits.push_back(p.limit);
  return limits;
}

std::array<double, kFeedLimits> limit_shares(const std::vector<FeedLimit>& per_point) {
  std::array<double, kFeedLimits> shares{};
  if (per_point.size() < 2) return shares;
  const double interval = 1.0 / static_cast<double>(per_point.size() - 1);
  for (std::size_t i = 0; i + 1 < per_point.size(); ++i)
    shares[static_cast<std::size_t>(per_point[i])] += interval;
  return shares;
}

QString describe_limit_shares(const std::vector<FeedLimit>& per_point) {
  return describe_limit_shares(limit_shares(per_point));
}

QString describe_limit_shares(const std::array<double, kFeedLimits>& shares) {
  std::vector<FeedLimit> order;
  for (std::size_t l = 0; l < kFeedLimits; ++l)
    if (shares[l] >= 0.005) order.push_back(static_cast<FeedLimit>(l));
  std::stable_sort(order.begin(), order.end(), [&](FeedLimit a, FeedLimit b) {
    return shares[static_cast<std::size_t>(a)] > shares[static_cast<std::size_t>(b)];
  });
  QStringList parts;
  for (const FeedLimit l : order) {
    const long percent = std::lround(100.0 * shares[static_cast<std::size_t>(l)]);
    parts << (parts.isEmpty() ? QString("%1 over %2 % of the path") : QString("%1 %2 %"))
                 .arg(feed_limit_name(l))
                 .arg(percent);
  }
  return "bound by the " + parts.join(", the ");
}

}  // namespace archi::console
