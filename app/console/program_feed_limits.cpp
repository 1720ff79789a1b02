#include "program_feed_limits.hpp"

#include <algorithm>

#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi::console {
namespace {

bool on_rapid(const Segment& s, const Program& program) {
  const Block* block = program.block_at(s.source_line);
  return block != nullptr && block->motion == Motion::rapid;
}

// The plan's grid points on the run's path: s of the chain → its segment, and the fraction of it.
void append_points(const std::vector<Segment>& run, const FeedPlan& plan, const Program& program,
                   ProgramFeedLimits& out) {
  std::size_t k = 0;
  for (const FeedSample& p : plan.points) {
    while (k + 1 < run.size() && p.s > plan.segment_ends[k]) ++k;
    const double from = k == 0 ? 0.0 : plan.segment_ends[k - 1];
    const double to = plan.segment_ends[k];
    const double local = to > from ? std::clamp((p.s - from) / (to - from), 0.0, 1.0) : 1.0;
    out.path.push_back(pose_along(run[k], local));
    out.limits.push_back(p.limit);
    out.rapid.push_back(on_rapid(run[k], program));
  }
}

}  // namespace

ProgramFeedLimits program_feed_limits(const Program& program, std::span<const FeedRun> runs) {
  ProgramFeedLimits out;
  for (const FeedRun& run : runs) append_points(run.path, run.plan, program, out);
  return out;
}

std::array<double, kFeedLimits> length_limit_shares(const ProgramFeedLimits& limits) {
  std::array<double, kFeedLimits> shares{};
  double total = 0.0;
  for (std::size_t i = 0; i + 1 < limits.path.size(); ++i) {
    const double length = (limits.path[i + 1] - limits.path[i]).head<2>().norm();
    shares[static_cast<std::size_t>(limits.limits[i])] += length;
    total += length;
  }
  if (total > 0.0)
    for (double& s : shares) s /= total;
  return shares;
}

}  // namespace archi::console
