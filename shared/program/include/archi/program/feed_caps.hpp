#pragma once
// The runs of a program's motion that the time-optimal feed plans as one path each
// (fastest_program.hpp, fastest_in_windows.hpp), and what it may not exceed along them: the
// program's F on feed moves (degrees a minute on a move that only
// turns), the rapid speed and turn rate on G0, each lowered near a lower one so that the
// smoothed motion keeps every piece's own. Not real-time.
#include <vector>

#include "archi/program/block.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/trajectory/segment.hpp"
#include "archi/trajectory/time_optimal_feed.hpp"

namespace archi {

/// `s` moves the nacelle (along XY or in θ): a dwell does not, and is no part of a run.
bool moves_along(const Segment& s);
/// The motion stops at the end of `s`, which ends a run: every law but the path law ends at
/// rest.
bool ends_at_rest(const Segment& s);

/// What `block` (the line segment `s` was planned from; none: no cap) asks of `s`.
FeedCap feed_cap_of(const Segment& s, const Block* block, const ProgramPlanning& planning);

/// The smoothed motion lags the plan by up to the smoothing time τ (time_optimal_feed.hpp,
/// "feed_segments"): its speed at a point is the plan's average over the last τ. The plan
/// takes at least d / F_max to pass a stretch d whose highest cap is F_max, so piece j is
/// within τ of piece k only if the distance between them is at most τ · F_max(j … k), the
/// highest finite cap from j to k. Each piece's cap is lowered to the lowest cap within that
/// reach, behind and ahead: then the smoothed feed stays within every piece's own cap (the rule
/// continuous_path.hpp follows for the programmed feed). The reach is local, so a window of a
/// run lowers its caps as the whole run does wherever the window reaches τ · F_max past them.
void lower_caps_near_lower_ones(const std::vector<Segment>& run, std::vector<FeedCap>& caps,
                                double smoothing_time);

}  // namespace archi
