#include "checked_program.hpp"

#include <algorithm>
#include <deque>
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

/// The block of a program line, nullptr where it holds none.
using BlockAt = std::function<const Block*(int line)>;

/// Whether each planned segment, in order, comes from a G0 line (its block from `block_at`).
/// Run from a line, that line's own segments are rapids only if it is a G0, but the approach
/// before them always is (it carries that line's number, and starts away from where it leads).
class RapidSegments {
 public:
  RapidSegments(BlockAt block_at, int line, const std::optional<Pose>& line_start)
      : block_at_(std::move(block_at)),
        line_(line),
        line_start_(line_start.value_or(Pose::Zero())) {}

  bool operator()(const Segment& s) {
    const bool leading = leading_ && line_ > 0 && s.source_line == line_;
    const bool first = first_;
    leading_ = leading;
    first_ = false;
    if (leading) {
      if (!line_rapid_) {
        const Block* chosen = block_at_(line_);
        line_rapid_ = chosen != nullptr && chosen->motion == Motion::rapid;
      }
      return (first && (s.start - line_start_).norm() > 1e-9) || *line_rapid_;
    }
    const Block* b = block_at_(s.source_line);
    return b != nullptr && b->motion == Motion::rapid;
  }

 private:
  BlockAt block_at_;
  int line_;
  Pose line_start_;
  std::optional<bool> line_rapid_;  ///< the chosen line is a G0: asked at its first segment
  bool leading_ = true, first_ = true;
};

/// The blocks a windowed planner has read through tap() and not yet left behind: each
/// segment's line (its G0, its F) as the planner's segments come, in line order, without the
/// program parsed whole. It holds the blocks of the planner's window and its look-ahead.
class BlocksInFlight {
 public:
  /// `from_line`: the line the program runs from (0: all of it); the earlier lines, which the
  /// planner reads only to reach it, are not kept.
  explicit BlocksInFlight(int from_line) : from_line_(from_line) {}

  /// `source`, every block it gives kept until at() leaves it behind.
  BlockSource tap(BlockSource source) const {
    return [source = std::move(source), blocks = blocks_,
            from = from_line_]() -> ProgramResult<std::optional<Block>> {
      ProgramResult<std::optional<Block>> b = source();
      if (b && *b && (*b)->line >= from) blocks->push_back(**b);
      return b;
    };
  }

  /// The block of `line`, or nullptr; the blocks of earlier lines are dropped (the segments
  /// come in line order).
  const Block* at(int line) {
    while (!blocks_->empty() && blocks_->front().line < line) blocks_->pop_front();
    return !blocks_->empty() && blocks_->front().line == line ? &blocks_->front() : nullptr;
  }

 private:
  int from_line_;
  std::shared_ptr<std::deque<Block>> blocks_ = std::make_shared<std::deque<Block>>();
};

/// The block lookup of a program held whole.
BlockAt blocks_in(const Program& program) {
  return [&program](int line) { return program.block_at(line); };
}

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
                        RapidSegments(blocks_in(program), 0, std::nullopt));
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
                                  RapidSegments(blocks_in(program), line, from->line_start));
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

/// The program `text` (kept alive by the planner) from `line` on (0: all of it) planned in
/// windows from `start`, checked against `limits`; where the chosen line starts, into
/// `line_start`; the blocks it reads through `in_flight` where given.
ProgramResult<WindowedPlanner> planner_from_line(const std::shared_ptr<const ProgramText>& text,
                                                 int line, const Pose& start,
                                                 const ProgramPlanning& planning,
                                                 const LimitCheck& limits,
                                                 std::optional<Pose>* line_start = nullptr,
                                                 const BlocksInFlight* in_flight = nullptr) {
  BlockSource blocks = blocks_of(text);
  if (in_flight) blocks = in_flight->tap(std::move(blocks));
  if (line > 0) {
    ProgramResult<BlocksFromLine> from =
        blocks_from_line(std::move(blocks), line, start, planning.work_offsets);
    if (!from) return from.error();
    if (line_start) *line_start = from->line_start;
    blocks = std::move(from.value().blocks);
  }
  return WindowedPlanner(std::move(blocks), start, planning, limits);
}

/// Adds `more` to the stretches near a limit that `plot` keeps, at most kMostNearStretches
/// of them once done (trimmed as they come to twice that).
void add_near(Backplot& plot, std::vector<NearStretch> more) {
  plot.near.insert(plot.near.end(), std::make_move_iterator(more.begin()),
                   std::make_move_iterator(more.end()));
  if (plot.near.size() > 2 * kMostNearStretches) plot.near_dropped += keep_nearest(plot.near);
}

/// At the programmed feed: planned in windows once through, its summaries kept.
CheckedProgram check_in_windows(std::shared_ptr<const ProgramText> text, int line,
                                const Pose& start, const MachineConfig& config,
                                const WorkOffsets& offsets,
                                const std::function<bool()>& cancelled) {
  CheckedProgram c;
  const ProgramPlanning planning = program_planning(config, offsets);
  const LimitCheck limits{config.machine, config.control, {}};
  LimitCheck checked = limits;
  checked.options.cancelled = cancel_hook(cancelled);
  std::optional<Pose> line_start;
  BlocksInFlight in_flight(line);
  ProgramResult<WindowedPlanner> planned =
      planner_from_line(text, line, start, planning, checked, &line_start, &in_flight);
  if (!planned) {
    c.error = planned.error();
    return c;
  }
  WindowedPlanner& windows = planned.value();
  RapidSegments rapid([&in_flight](int l) { return in_flight.at(l); }, line, line_start);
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
      feed.add(s, programmed_feed(in_flight.at(s.source_line), planning));
    }
    add_near(c.backplot, near_stretches(config.machine, config.near, *part));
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
  c.backplot.near_dropped += keep_nearest(c.backplot.near);
  c.feed = std::move(feed).result();
  if (!c.verdict.ok) {
    c.error = ProgramError{c.backplot.refused_line, 0, c.verdict.reason};
    return c;
  }
  c.ok = true;
  c.to_run = [text = std::move(text), line, start, planning, limits,
              total = c.segments]() -> std::unique_ptr<SegmentSource> {
    ProgramResult<WindowedPlanner> again = planner_from_line(text, line, start, planning, limits);
    if (!again) return nullptr;
    return std::make_unique<PlannedSegments>(std::move(again).value(), total, nullptr);
  };
  return c;
}

/// At the time-optimal feed: parsed and planned whole, its segments kept to run.
CheckedProgram check_whole(const ProgramText& text, int line, const Pose& start,
                           const MachineConfig& config, const WorkOffsets& offsets,
                           const std::function<bool()>& cancelled) {
  CheckedProgram c;
  // fastest_program plans each run between two stops as one and takes the whole Program: for
  // this mode only it is parsed whole here, and freed when the check ends (its segments are
  // kept to run). Until fastest_program plans in windows too, a program of 10⁶ lines holds
  // its parsed blocks (264 B a line) for as long as this check.
  ProgramCheck whole;
  {
    const ParsedProgram program = parse_program(text.view());
    if (!program) {
      c.error = program.error();
      return c;
    }
    whole = check_from_line(program.value(), line, start, config, offsets, true, cancelled);
  }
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
  c.backplot.near_dropped = keep_nearest(c.backplot.near);
  c.feed = std::move(whole.feed);
  if (c.ok) c.to_run = held_segments(std::move(whole.segments));
  return c;
}

}  // namespace

CheckedProgram check_program(std::shared_ptr<const ProgramText> text, int line, const Pose& start,
                             const MachineConfig& config, const WorkOffsets& offsets,
                             const std::function<bool()>& cancelled) {
  if (config.path.feed_planning == FeedPlanning::time_optimal)
    return check_whole(*text, line, start, config, offsets, cancelled);
  return check_in_windows(std::move(text), line, start, config, offsets, cancelled);
}

}  // namespace archi::console
