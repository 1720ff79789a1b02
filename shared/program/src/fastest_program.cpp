#include "archi/program/fastest_program.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "archi/motion/fastest_motion.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/time_optimal_feed.hpp"

namespace archi {
namespace {

// A run the time-optimal planner cannot follow, with the program line it starts on.
struct RunError {
  int line = 0;
  std::string what;
};

bool moves(const Segment& s) {
  return path_length(s) > 0.0 || std::abs(s.end.z() - s.start.z()) > 0.0;
}

// The motion stops at the end of `s`: every law but the path law ends at rest.
bool ends_at_rest(const Segment& s) {
  return s.profile != Profile::path || !(std::abs(s.law.rate_out) > 1e-12);
}

// What the program asks of the segment's line: its F, or the rapid speed on G0.
FeedCap cap_of(const Segment& s, const Program& program, const ProgramPlanning& planning) {
  FeedCap cap;
  const Block* block = program.block_at(s.source_line);
  if (block == nullptr || !block->motion) return cap;
  if (*block->motion == Motion::rapid) return {planning.rapid_speed, planning.rapid_turn_rate};
  if (!block->feed_mm_per_min) return cap;
  const double f = *block->feed_mm_per_min * planning.feed_override;
  if (path_length(s) > 0.0)
    cap.speed = f / 60000.0;  // mm/min → m/s
  else
    cap.turn_rate = radians(f) / 60.0;  // a move that only turns: F in degrees a minute
  return cap;
}

// How far along a run the distance measure of each piece reaches: its start and end.
struct Span {
  double begin = 0.0, end = 0.0;
};

// The lowest of `limit(j)` over the pieces within `reach` of piece k, behind and ahead.
template <typename Limit>
double lowest_near(const std::vector<Span>& spans, std::size_t k, double reach, Limit limit) {
  double lowest = limit(k);
  for (std::size_t j = k; j-- > 0 && spans[j].end >= spans[k].begin - reach;)
    lowest = std::min(lowest, limit(j));
  for (std::size_t j = k + 1; j < spans.size() && spans[j].begin <= spans[k].end + reach; ++j)
    lowest = std::min(lowest, limit(j));
  return lowest;
}

// The smoothed motion lags the plan by up to the smoothing time τ (trajectory/
// time_optimal_feed.hpp, "feed_segments"): its speed at a point is the plan's average over the
// last τ. So each piece's cap is lowered to the lowest cap within the distance the fastest cap
// covers in τ, behind and ahead: then the smoothed feed stays within every piece's own cap (the
// rule continuous_path.hpp follows for the programmed feed).
void lower_caps_near_lower_ones(const std::vector<Segment>& run, std::vector<FeedCap>& caps,
                                double smoothing_time) {
  std::vector<Span> along(run.size()), turning(run.size());
  double fastest = 0.0, fastest_turn = 0.0, at = 0.0, angle = 0.0;
  for (std::size_t k = 0; k < run.size(); ++k) {
    along[k] = {at, at += path_length(run[k])};
    turning[k] = {angle, angle += std::abs(run[k].end.z() - run[k].start.z())};
    if (std::isfinite(caps[k].speed)) fastest = std::max(fastest, caps[k].speed);
    if (std::isfinite(caps[k].turn_rate)) fastest_turn = std::max(fastest_turn, caps[k].turn_rate);
  }
  const std::vector<FeedCap> given = caps;
  for (std::size_t k = 0; k < run.size(); ++k) {
    caps[k].speed = lowest_near(along, k, fastest * smoothing_time,
                                [&](std::size_t j) { return given[j].speed; });
    caps[k].turn_rate = lowest_near(turning, k, fastest_turn * smoothing_time,
                                    [&](std::size_t j) { return given[j].turn_rate; });
  }
}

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
    if (!moves(s)) {
      flush();
      out.push_back(s);
      continue;
    }
    run.push_back(s);
    caps.push_back(cap_of(s, program, planning));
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
