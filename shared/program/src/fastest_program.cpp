#include "archi/program/fastest_program.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "archi/motion/fastest_motion.hpp"
#include "archi/program/feed_caps.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/time_optimal_feed.hpp"

namespace archi {
namespace {

// A run the time-optimal planner cannot follow, with the program line it starts on.
struct RunError {
  int line = 0;
  std::string what;
};

// The runs of `motion` between stops, each planned as one path within `headroom` (its plan
// kept in `runs`); segments that do not move (dwells) as they are.
std::vector<Segment> plan_runs(const std::vector<Segment>& motion, const Program& program,
                               const ProgramPlanning& planning, const Machine& machine,
                               const ControlSettings& control, const FeedHeadroom& headroom,
                               std::vector<FeedRun>& runs) {
  FeedPlanOptions options = feed_plan_options(machine, control, headroom);
  options.smoothing_time = planning.path.smoothing_time;
  std::vector<Segment> out;
  std::vector<Segment> run;
  std::vector<FeedCap> caps;
  auto flush = [&] {
    if (run.empty()) return;
    lower_caps_near_lower_ones(run, caps, planning.path.smoothing_time);
    try {
      FeedPlan plan = plan_time_optimal_chain(machine, run, caps, options);
      const std::vector<Segment> timed =
          chain_feed_segments(run, plan, planning.path.smoothing_time);
      out.insert(out.end(), timed.begin(), timed.end());
      runs.push_back(FeedRun{run, std::move(plan)});
    } catch (const FeedPlanError& e) {
      throw RunError{std::max(0, run.front().source_line), e.what()};
    }
    run.clear();
    caps.clear();
  };
  for (const Segment& s : motion) {
    if (!moves_along(s)) {
      flush();
      out.push_back(s);
      continue;
    }
    run.push_back(s);
    caps.push_back(feed_cap_of(s, program.block_at(s.source_line), planning));
    if (ends_at_rest(s)) flush();
  }
  flush();
  return out;
}

}  // namespace

FastestProgram fastest_program(const Program& program, const Pose& start,
                               const ProgramPlanning& planning, const Machine& machine,
                               const ControlSettings& control, const PlanCheckOptions& options) {
  FastestProgram out{plan_program(program, start, planning), {}, 0.0, {}};
  if (!out.planned) return out;
  const PlannedMotion programmed = *out.planned;
  FastestMotion fastest;
  try {
    fastest = fastest_within_check(
        machine, control,
        [&](const FeedHeadroom& headroom) {
          out.runs.clear();  // the last attempt's are those of the motion returned
          return plan_runs(programmed.segments, program, planning, machine, control, headroom,
                           out.runs);
        },
        options);
  } catch (const RunError& e) {
    out.planned = ProgramError{e.line, 0, "time-optimal feed: " + e.what};
    return out;
  }
  out.verdict = fastest.verdict;
  out.force_headroom = fastest.force_headroom;
  // A refusal comes back with the segments it refused, whatever their number.
  if (fastest.verdict.ok && fastest.segments.size() > planning.max_segments) {
    out.planned = ProgramError{
        0, 0,
        "at the time-optimal feed the program needs " + std::to_string(fastest.segments.size()) +
            " segments, more than the " + std::to_string(planning.max_segments) +
            " planned at once" + "; split it into smaller programs"};
    return out;
  }
  PlannedMotion motion = programmed;
  motion.segments = std::move(fastest.segments);
  out.planned = std::move(motion);
  return out;
}

}  // namespace archi
