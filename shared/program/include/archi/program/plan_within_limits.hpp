#pragma once
// A program planned so that the core's plan check passes it: the continuous path's feed is
// planned against the path acceleration and F (continuous_path.hpp); the drives' speed and
// force limits come in through the model. First every line of the blended path whose F would
// drive a drive past its speed limit (the Jacobian along the planned path) gets the lower F
// the drives allow there (ProgramPlanning::line_feed_scale). Then, where the plan check still
// refuses a blended feed segment for a drive's speed or force, the lines whose path lies near
// the refusal are slowed further and the program planned again, a few times at most. What
// still fails is returned with the check's own reason. Not real-time.
#include <span>

#include "archi/config/control_settings.hpp"
#include "archi/model/machine.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/program/plan_program.hpp"

namespace archi {

/// Plans of a program after its first, at most, that slow lines for a refusal.
inline constexpr int kMostLimitReplans = 12;

struct LimitedPlan {
  PlannedProgram planned;    ///< the last plan (an error if the program itself has one)
  PlanVerdict verdict;       ///< the plan check of it (ok = the core will accept it)
  ProgramPlanning planning;  ///< with the feed scales it needed
  int replans = 0;           ///< plans after the first
};

/// Plans `program` from `start` and checks it for `machine` under `control`, slowing the lines
/// of the blended path where a drive's speed or force is refused. `options.cancelled` is
/// passed to every check.
LimitedPlan plan_within_limits(const Program& program, const Pose& start,
                               const ProgramPlanning& planning, const Machine& machine,
                               const ControlSettings& control,
                               const PlanCheckOptions& options = {});

/// The first step: every line from `from_line` on whose blended path in `segments` (planned
/// from `blocks`, consecutive blocks in line order) a drive would follow faster than its limit
/// at the line's F, by the Jacobian at mid-segment, gets in planning.line_feed_scale the
/// factor (the lowest over its segments) that brings it under.
void slow_for_drive_speed(std::span<const Block> blocks, std::span<const Segment> segments,
                          const Machine& machine, ProgramPlanning& planning, int from_line = 0);

/// The second: after `verdict` refused `refused` for a drive's speed or force on the blended
/// path, the lines from `from_line` on whose path in `segments` passes near the refusal get
/// the lower feed it asks. False, changing nothing, where a lower feed would not help (another
/// refusal, or one on a segment at rest at both ends).
bool slow_near_refusal(const PlanVerdict& verdict, const Segment& refused,
                       std::span<const Segment> segments, const Limits& limits,
                       ProgramPlanning& planning, int from_line = 0);

}  // namespace archi
