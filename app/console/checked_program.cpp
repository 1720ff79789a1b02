#include "checked_program.hpp"

#include <algorithm>
#include <iterator>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include "archi/program/plan_in_windows.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/program/plan_within_limits.hpp"
#include "archi/program/planned_segments.hpp"
#include "archi/program/program_source.hpp"
#include "archi/program/run_from_line.hpp"
#include "backplot_path.hpp"
#include "held_segments.hpp"

namespace archi::console {
namespace {

/// The planner's settings for `config` in the work coordinates of `offsets`.
ProgramPlanning program_planning(const MachineConfig& config, const WorkOffsets& offsets) {
  ProgramPlanning planning;
  planning.path = config.path;
  planning.work_offsets = offsets;
  return planning;
}

constexpr const char* kCancelled =
    "the check was cancelled: the program, its start or the strategy changed";

/// The plan check's cancellation hook for `cancelled` (none if it is empty): it says why.
std::function<bool(std::string&)> cancel_hook(const std::function<bool()>& cancelled) {
  if (!cancelled) return {};
  return [cancelled](std::string& why) {
    why = kCancelled;
    return cancelled();
  };
}

/// Adds to `check` (of `program`) what the Program tab draws of it.
void describe_feed(ProgramCheck& check, const Program& program, const MachineConfig& config,
                   const WorkOffsets& offsets) {
  check.feed = feed_along_path(program, check.segments, program_planning(config, offsets));
  check.limits =
      check.time_optimal ? program_feed_limits(program, check.runs) : ProgramFeedLimits{};
  check.near = near_stretches(config.machine, config.near, check.segments);
}

/// Whether each planned segment, in order, comes from a G0 line. Run from a line, that line's
/// own segments are rapids only if it is a G0, but the approach before them always is (it
/// carries that line's number, and starts away from where it leads).
class RapidSegments {
 public:
  RapidSegments(const Program& program, int line, const std::optional<Pose>& line_start)
      : program_(program), line_(line), line_start_(line_start.value_or(Pose::Zero())) {
    const Block* chosen = program.block_at(line);
    line_rapid_ = chosen != nullptr && chosen->motion == Motion::rapid;
  }

  bool operator()(const Segment& s) {
    const bool leading = leading_ && line_ > 0 && s.source_line == line_;
    const bool first = first_;
    leading_ = leading;
    first_ = false;
    if (leading) return (first && (s.start - line_start_).norm() > 1e-9) || line_rapid_;
    const Block* b = program_.block_at(s.source_line);
    return b != nullptr && b->motion == Motion::rapid;
  }

 private:
  const Program& program_;
  int line_;
  Pose line_start_;
  bool line_rapid_ = false;
  bool leading_ = true, first_ = true;
};

/// plan_and_check, each segment's G0 flag given by `rapid`.
ProgramCheck plan_and_check(const Program& program, const Pose& start, const MachineConfig& config,
                            const WorkOffsets& offsets, const std::function<bool()>& cancelled,
                            RapidSegments rapid) {
  ProgramCheck c;
  const ProgramPlanning planning = program_planning(config, offsets);
  PlanCheckOptions options;
  options.cancelled = cancel_hook(cancelled);
  // The feed as the configuration (or the Time-optimal checkbox) asks: as fast as the drives
  // allow never above F, or F with the lines slowed where the drives need it.
  PlannedProgram planned = ProgramError{};
  if (config.path.feed_planning == FeedPlanning::time_optimal) {
    const FastestProgram fastest =
        fastest_program(program, start, planning, config.machine, config.control, options);
    planned = fastest.planned;
    c.verdict = fastest.verdict;
    c.time_optimal = true;
    c.runs = fastest.runs;
  } else {
    const LimitedPlan limited =
        plan_within_limits(program, start, planning, config.machine, config.control, options);
    planned = limited.planned;
    c.verdict = limited.verdict;
  }
  if (!planned) {
    c.error = planned.error();
    return c;
  }
  c.segments = planned->segments;
  c.duration_s = planned->duration();
  c.rapid.reserve(c.segments.size());
  for (const Segment& s : c.segments) c.rapid.push_back(rapid(s));
  if (!c.verdict.ok) {
    const int line = c.verdict.segment >= 0
                         ? c.segments[static_cast<std::size_t>(c.verdict.segment)].source_line
                         : 0;
    c.error = ProgramError{line, 0, c.verdict.reason};
    return c;
  }
  c.ok = true;
  return c;
}

}  // namespace

ProgramCheck plan_and_check(const Program& program, const Pose& start, const MachineConfig& config,
                            const WorkOffsets& offsets, const std::function<bool()>& cancelled) {
  return plan_and_check(program, start, config, offsets, cancelled,
                        RapidSegments(program, 0, std::nullopt));
}

ProgramCheck check_from_line(const Program& program, int line, const Pose& start,
                             const MachineConfig& config, const WorkOffsets& offsets, bool drawn,
                             const std::function<bool()>& cancelled) {
  if (line <= 0) {
    ProgramCheck c = plan_and_check(program, start, config, offsets, cancelled);
    if (drawn && !(cancelled && cancelled())) describe_feed(c, program, config, offsets);
    return c;
  }
  const ProgramResult<ProgramFromLine> from = program_from_line(program, line, start, offsets);
  if (!from) {
    ProgramCheck c;
    c.error = from.error();
    return c;
  }
  // The G0 flags from the program's own lines: the approach carries the chosen line's number.
  ProgramCheck c = plan_and_check(from->program, start, config, offsets, cancelled,
                                  RapidSegments(program, line, from->line_start));
  if (drawn && !(cancelled && cancelled())) describe_feed(c, from->program, config, offsets);
  return c;
}

namespace {

/// The backplot's pieces from `path`.
void keep_path(const BackplotPath& path, Backplot& plot) {
  plot.segments = path.pieces();
  plot.rapid = path.rapid();
  plot.tolerance_m = path.tolerance();
}

/// `program` (kept alive by the planner) from `line` on (0: all of it) planned in windows from
/// `start`, checked against `limits`; where the chosen line starts, into `line_start`.
ProgramResult<WindowedPlanner> planner_from_line(const std::shared_ptr<const Program>& program,
                                                 int line, const Pose& start,
                                                 const ProgramPlanning& planning,
                                                 const LimitCheck& limits,
                                                 std::optional<Pose>* line_start = nullptr) {
  BlockSource blocks = [program, all = blocks_of(*program)] { return all(); };
  if (line > 0) {
    ProgramResult<BlocksFromLine> from =
        blocks_from_line(std::move(blocks), line, start, planning.work_offsets);
    if (!from) return from.error();
    if (line_start) *line_start = from->line_start;
    blocks = std::move(from.value().blocks);
  }
  return WindowedPlanner(std::move(blocks), start, planning, limits);
}

/// At the programmed feed: planned in windows once through, its summaries kept.
CheckedProgram check_in_windows(std::shared_ptr<const Program> program, int line, const Pose& start,
                                const MachineConfig& config, const WorkOffsets& offsets,
                                const std::function<bool()>& cancelled) {
  CheckedProgram c;
  const ProgramPlanning planning = program_planning(config, offsets);
  const LimitCheck limits{config.machine, config.control, {}};
  LimitCheck checked = limits;
  checked.options.cancelled = cancel_hook(cancelled);
  std::optional<Pose> line_start;
  ProgramResult<WindowedPlanner> planned =
      planner_from_line(program, line, start, planning, checked, &line_start);
  if (!planned) {
    c.error = planned.error();
    return c;
  }
  WindowedPlanner& windows = planned.value();
  RapidSegments rapid(*program, line, line_start);
  BackplotPath path;
  FeedAlongPathReducer feed;
  std::size_t before = 0;  // segments committed before the part
  while (!windows.done()) {
    if (cancelled && cancelled()) {
      c.error = ProgramError{0, 0, kCancelled};
      return c;
    }
    const ProgramResult<std::span<const Segment>> part = windows.next();
    if (!part) {
      c.error = part.error();
      return c;
    }
    for (const Segment& s : *part) {
      path.add(s, rapid(s));
      feed.add(s, programmed_feed(s, *program, planning));
    }
    std::vector<NearStretch> near = near_stretches(config.machine, config.near, *part);
    c.backplot.near.insert(c.backplot.near.end(), std::make_move_iterator(near.begin()),
                           std::make_move_iterator(near.end()));
    const PlanVerdict& verdict = windows.verdict();
    const auto refused = static_cast<std::size_t>(verdict.segment);
    if (!verdict.ok && c.backplot.refused_line == 0 && verdict.segment >= 0 && refused >= before &&
        refused < before + part->size()) {
      c.backplot.refused_line = (*part)[refused - before].source_line;
      c.backplot.refused_pose = verdict.pose;
    }
    before += part->size();
  }
  c.segments = windows.committed();
  c.duration_s = windows.duration();
  c.end = c.segments > 0 ? windows.end() : start;
  c.verdict = windows.verdict();
  keep_path(path, c.backplot);
  c.feed = std::move(feed).result();
  if (!c.verdict.ok) {
    c.error = ProgramError{c.backplot.refused_line, 0, c.verdict.reason};
    return c;
  }
  c.ok = true;
  c.to_run = [program = std::move(program), line, start, planning, limits,
              total = c.segments]() -> std::unique_ptr<SegmentSource> {
    ProgramResult<WindowedPlanner> again =
        planner_from_line(program, line, start, planning, limits);
    if (!again) return nullptr;
    return std::make_unique<PlannedSegments>(std::move(again).value(), total, nullptr);
  };
  return c;
}

/// At the time-optimal feed: planned whole, its segments kept to run.
CheckedProgram check_whole(const Program& program, int line, const Pose& start,
                           const MachineConfig& config, const WorkOffsets& offsets,
                           const std::function<bool()>& cancelled) {
  ProgramCheck whole = check_from_line(program, line, start, config, offsets, true, cancelled);
  CheckedProgram c;
  c.ok = whole.ok;
  c.error = whole.error;
  c.segments = whole.segments.size();
  c.duration_s = whole.duration_s;
  c.end = whole.segments.empty() ? start : whole.segments.back().end;
  c.verdict = whole.verdict;
  c.time_optimal = whole.time_optimal;
  BackplotPath path;
  for (std::size_t k = 0; k < whole.segments.size(); ++k)
    path.add(whole.segments[k], whole.rapid[k]);
  keep_path(path, c.backplot);
  const auto refused = static_cast<std::size_t>(whole.verdict.segment);
  if (!whole.ok && whole.verdict.segment >= 0 && refused < whole.segments.size()) {
    c.backplot.refused_line = whole.segments[refused].source_line;
    c.backplot.refused_pose = whole.verdict.pose;
  }
  c.backplot.limits = std::move(whole.limits);
  c.backplot.near = std::move(whole.near);
  c.feed = std::move(whole.feed);
  if (c.ok) c.to_run = held_segments(std::move(whole.segments));
  return c;
}

}  // namespace

CheckedProgram check_program(std::shared_ptr<const Program> program, int line, const Pose& start,
                             const MachineConfig& config, const WorkOffsets& offsets,
                             const std::function<bool()>& cancelled) {
  if (config.path.feed_planning == FeedPlanning::time_optimal)
    return check_whole(*program, line, start, config, offsets, cancelled);
  return check_in_windows(std::move(program), line, start, config, offsets, cancelled);
}

}  // namespace archi::console
