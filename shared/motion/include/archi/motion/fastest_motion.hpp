#pragma once
// The fastest motion along a path that the plan check accepts: the time-optimal feed
// (trajectory/time_optimal_feed.hpp) within a force headroom, checked by check_plan() as the core
// will check it, the headroom lowered in small steps where the smoothed motion still exceeds a
// limit somewhere (its moving average can lift a feed-change force a few percent above the plan).
// Not real-time: archi-ctl and archi-sim plan with it before a motion.
#include <functional>
#include <vector>

#include "archi/config/control_settings.hpp"
#include "archi/model/machine.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/trajectory/segment.hpp"
#include "archi/trajectory/time_optimal_feed.hpp"

namespace archi {

struct FastestMotion {
  /// From rest to rest along the path; when the check refuses them, the last try's (which
  /// `verdict.segment` indexes): run them only if `verdict.ok`.
  std::vector<Segment> segments;
  FeedPlan plan;                ///< the feed before smoothing: ṡ and what binds per grid point
  PlanVerdict verdict;          ///< the plan check's, of `segments` or of the last try
  double force_headroom = 0.0;  ///< the fraction of the force limit planned within
  double duration() const;      ///< s
};

/// Plans `path` (its duration and law ignored) as fast as `machine`'s drives allow under
/// `control`'s strategy and preload, smoothed over `smoothing_time` (s), starting at the default
/// FeedHeadroom and lowering the force headroom by 2 % of the limit up to four times. Throws
/// FeedPlanError where no feed can follow the path; a motion the plan check still refuses comes
/// back with its verdict.
FastestMotion fastest_motion(const Machine& machine, const ControlSettings& control,
                             const Segment& path, double smoothing_time);

/// The same back-off for any time-optimal planner: `plan(headroom)` returns the motion planned
/// within `headroom`; it is checked under `control` with `options`, and planned again with less
/// force headroom while the check refuses it for a drive's force or speed. `plan` left empty.
FastestMotion fastest_within_check(
    const Machine& machine, const ControlSettings& control,
    const std::function<std::vector<Segment>(const FeedHeadroom& headroom)>& plan,
    const PlanCheckOptions& options = {});

}  // namespace archi
