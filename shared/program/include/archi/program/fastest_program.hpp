#pragma once
// A program at the fastest feed the drives allow ([motion] feed_planning = "time-optimal"),
// never above what it asks for: F on feed moves (F read as degrees a minute on a move that only
// turns), the rapid speed and turn rate on G0. Its path is plan_program()'s (blended corners,
// exact stops, dwells); each run between two stops is planned as one path by
// plan_time_optimal_chain() under the drives' speed and force limits through the model, every
// feed change included (trajectory/time_optimal_feed.hpp); the whole is checked as the core
// checks it, with less force headroom while the check refuses it (fastest_within_check()).
// Not real-time.
#include <vector>

#include "archi/config/control_settings.hpp"
#include "archi/model/machine.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/trajectory/time_optimal_feed.hpp"

namespace archi {

/// A run between two stops as the feed planner planned it: the programmed segments it follows
/// (s runs along them, FeedPlan::segment_ends) and its plan, with what binds at each point.
struct FeedRun {
  std::vector<Segment> path;
  FeedPlan plan;
};

struct FastestProgram {
  PlannedProgram planned;       ///< the motion (run it only if `verdict.ok`), or an error
  PlanVerdict verdict;          ///< the plan check of it (ok: the core will accept it)
  double force_headroom = 0.0;  ///< the fraction of the force limit it was planned within
  std::vector<FeedRun> runs;    ///< the plans `planned` was made from, in path order
};

/// Plans `program` from `start` (planning.path.smoothing_time smooths each run) as fast as
/// `machine` allows under `control`'s strategy and preload. A run the planner cannot follow
/// (out of reach, no feed within the limits) is returned as an error on its first line; a
/// motion the plan check refuses (checked with `options`) comes back with the verdict, and its
/// segments are those it refused.
FastestProgram fastest_program(const Program& program, const Pose& start,
                               const ProgramPlanning& planning, const Machine& machine,
                               const ControlSettings& control,
                               const PlanCheckOptions& options = {});

}  // namespace archi
