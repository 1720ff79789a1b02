#include "archi/program/plan_in_windows.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "archi/program/plan_within_limits.hpp"

namespace archi {
namespace {

constexpr double kMetresPerMinute = 60000.0;  ///< mm/min in m/s
/// The share of the angular acceleration θ's bend may take (continuous_path.cpp's kBendShare),
/// and how much steeper θ may turn in a corner's window than along the moves next to it.
constexpr double kBendShare = 0.5;
constexpr double kWindowSlope = 2.0;
constexpr double kContextMargin = 2.0;    ///< both reaches taken this many times over
constexpr double kMinLength = 1.0e-9;     ///< m: less XY motion than this is a turn alone
constexpr double kLookAheadSlack = 1.25;  ///< blocks read beyond what the mean length asks

/// m: the chord distance along the programmed points from junction 0 to each junction.
std::vector<double> distances(const std::vector<PlanJunction>& junctions) {
  std::vector<double> d(junctions.size(), 0.0);
  for (std::size_t k = 1; k < junctions.size(); ++k)
    d[k] = d[k - 1] + (junctions[k].at.head<2>() - junctions[k - 1].at.head<2>()).norm();
  return d;
}

}  // namespace

WindowedPlanner::WindowedPlanner(BlockSource source, const Pose& start, ProgramPlanning planning,
                                 std::optional<LimitCheck> limits, WindowSizes sizes)
    : source_(std::move(source)),
      planning_(std::move(planning)),
      limits_(std::move(limits)),
      sizes_(sizes),
      first_(start_junction(start, planning_.work_offsets)),
      look_ahead_(std::max<std::size_t>(sizes.context_blocks, 1)),
      end_(start),
      offsets_(planning_.work_offsets) {
  sizes_.committed_blocks = std::max<std::size_t>(sizes_.committed_blocks, 1);
}

std::optional<ProgramError> WindowedPlanner::read_until(std::size_t count) {
  while (blocks_.size() < count && !source_done_) {
    ProgramResult<std::optional<Block>> block = source_();
    if (!block) return block.error();
    if (!*block) {
      source_done_ = true;
      break;
    }
    blocks_.push_back(**block);
    source_done_ = blocks_.back().program_end;
  }
  most_blocks_ = std::max(most_blocks_, blocks_.size());
  return std::nullopt;
}

double WindowedPlanner::context_distance(const PlannedPart& part) const {
  const PathSettings& path = planning_.path;
  double fastest = 0.0, steepest = 0.0;  // m/s, rad/m
  for (std::size_t k = 0; k + 1 < part.junctions.size() && k < blocks_.size(); ++k) {
    const Block& b = blocks_[k];
    if (!b.moves() || b.motion == Motion::rapid || !b.feed_mm_per_min) continue;
    const Pose step = part.junctions[k + 1].at - part.junctions[k].at;
    const double length = step.head<2>().norm();
    if (!(length > kMinLength)) continue;
    fastest = std::max(fastest, *b.feed_mm_per_min / kMetresPerMinute * planning_.feed_override);
    steepest = std::max(steepest, std::abs(step.z()) / length);
  }
  if (!(fastest > 0.0)) return 0.0;
  double acceleration = path.acceleration;
  if (steepest > 0.0)
    acceleration = std::min(
        acceleration, (1.0 - kBendShare) * path.angular_acceleration / (kWindowSlope * steepest));
  const double stop = fastest * fastest / (2.0 * acceleration);
  const double smoothing = 2.0 * fastest * path.smoothing_time;
  return kContextMargin * (stop + smoothing);
}

ProgramResult<PlannedPart> WindowedPlanner::plan_window(ProgramResult<PlannedPart> part,
                                                        std::size_t commit_end, std::size_t& first,
                                                        std::size_t& last) {
  const std::span<const Block> window(blocks_);
  const int from_line = blocks_[commit_from_].line;
  const int to_line =
      commit_end < blocks_.size() ? blocks_[commit_end].line : std::numeric_limits<int>::max();
  ProgramPlanning planning = planning_;
  for (const auto& [line, scale] : scales_) planning.line_feed_scale[line] = scale;
  if (limits_)
    slow_for_drive_speed(window, part->motion.segments, limits_->machine, planning, from_line);
  auto commit_range = [&](const std::vector<Segment>& segments) {
    auto line_from = [&](int line) {
      return static_cast<std::size_t>(
          std::find_if(segments.begin(), segments.end(),
                       [&](const Segment& s) { return s.source_line >= line; }) -
          segments.begin());
    };
    first = line_from(from_line);
    last = line_from(to_line);
  };
  for (int replans = 0;; ++replans) {
    if (replans > 0 || planning.line_feed_scale != planning_.line_feed_scale) {
      part = plan_program_part(window, first_, planning);
      if (!part) return part;
      if (replans > 0) ++replans_;
    }
    std::vector<Segment>& segments = part.value().motion.segments;
    commit_range(segments);
    if (committed_ > 0 && first < last) segments[first].start = end_;  // joined exactly
    if (!limits_ || first == last) break;
    // Checked from the end of the last segment committed, which it must continue.
    std::vector<Segment> checked;
    if (committed_ > 0) checked.push_back(last_);
    checked.insert(checked.end(), segments.begin() + static_cast<std::ptrdiff_t>(first),
                   segments.begin() + static_cast<std::ptrdiff_t>(last));
    PlanCheckOptions options = limits_->options;
    options.start_time = committed_ > 0 ? last_.duration : 0.0;
    options.open_end = !(source_done_ && commit_end == blocks_.size());
    options.first_number = static_cast<int>(committed_) + (committed_ > 0 ? 0 : 1);
    PlanVerdict verdict = check_plan(limits_->machine, limits_->control, checked, options);
    // The refused segment in the window's, and in the program's, numbering.
    const std::size_t shift = committed_ > 0 ? 1 : 0;
    const bool in_window = verdict.segment >= static_cast<int>(shift);
    const bool slowed =
        !verdict.ok && in_window && replans < kMostLimitReplans &&
        slow_near_refusal(verdict,
                          segments[first + static_cast<std::size_t>(verdict.segment) - shift],
                          segments, limits_->machine.limits, planning, from_line);
    if (slowed) continue;
    // The peaks along the whole program: the largest of its windows'.
    const double speed = std::max(verdict_.peak_drive_speed, verdict.peak_drive_speed);
    const double force = std::max(verdict_.peak_drive_force, verdict.peak_drive_force);
    const double ramp = std::max(verdict_.peak_ramp_force, verdict.peak_ramp_force);
    if (!verdict.ok && verdict_.ok) {
      if (verdict.segment >= 0)
        verdict.segment += static_cast<int>(committed_) - static_cast<int>(shift);
      verdict_ = std::move(verdict);
    }
    verdict_.peak_drive_speed = speed;
    verdict_.peak_drive_force = force;
    verdict_.peak_ramp_force = ramp;
    break;
  }
  for (auto it = planning.line_feed_scale.lower_bound(from_line);
       it != planning.line_feed_scale.end() && it->first < to_line; ++it)
    scales_[it->first] = it->second;
  return part;
}

ProgramResult<std::span<const Segment>> WindowedPlanner::next() {
  out_.clear();
  if (done_) return std::span<const Segment>(out_);
  std::size_t commit_end = 0;
  ProgramResult<PlannedPart> part = ProgramError{};
  for (;;) {
    if (auto e = read_until(commit_from_ + sizes_.committed_blocks + look_ahead_)) return *e;
    part = plan_program_part(blocks_, first_, planning_);
    if (!part) return part.error();
    if (source_done_) {  // the window holds the program's end: all of it is committed
      commit_end = blocks_.size();
      break;
    }
    commit_end = std::min(commit_from_ + sizes_.committed_blocks, blocks_.size());
    const std::vector<double> d = distances(part->junctions);
    const double reach = context_distance(*part);
    if (blocks_.size() - commit_end >= sizes_.context_blocks && d.back() - d[commit_end] >= reach)
      break;
    // At least twice as many, and as many as the window's mean block length asks for.
    const double per_block = d.back() / static_cast<double>(blocks_.size());
    look_ahead_ =
        std::max(2 * look_ahead_,
                 per_block > 0.0 ? static_cast<std::size_t>(kLookAheadSlack * reach / per_block) + 1
                                 : std::size_t{0});
  }
  std::size_t first = 0, last = 0;
  part = plan_window(std::move(part), commit_end, first, last);
  if (!part) return part.error();
  const std::vector<Segment>& segments = part->motion.segments;
  out_.assign(segments.begin() + static_cast<std::ptrdiff_t>(first),
              segments.begin() + static_cast<std::ptrdiff_t>(last));
  ++windows_;
  committed_ += out_.size();
  for (const Segment& s : out_) duration_ += s.duration;
  if (commit_end == blocks_.size()) {
    done_ = true;
    end_ = part->motion.end;
    offsets_ = part->motion.work_offsets;
    return std::span<const Segment>(out_);
  }
  if (!out_.empty()) {
    end_ = out_.back().end;
    last_ = out_.back();
  }
  offsets_ = part->junctions[commit_end].work_offsets;
  // The next window's lead-in: the latest start that still reaches the context distance.
  const std::vector<double> d = distances(part->junctions);
  const double reach = context_distance(*part);
  std::size_t start = 0;
  for (std::size_t s = commit_end; s-- > 0;)
    if (commit_end - s >= sizes_.context_blocks && d[commit_end] - d[s] >= reach) {
      start = s;
      break;
    }
  first_ = part->junctions[start];
  blocks_.erase(blocks_.begin(), blocks_.begin() + static_cast<std::ptrdiff_t>(start));
  commit_from_ = commit_end - start;
  scales_.erase(scales_.begin(), scales_.lower_bound(blocks_.front().line));
  return std::span<const Segment>(out_);
}

}  // namespace archi
