#include "archi/program/fastest_in_windows.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "archi/program/feed_caps.hpp"
#include "archi/trajectory/path.hpp"

namespace archi {
namespace {

constexpr double kContextMargin = 2.0;     ///< R: the reaches taken this many times over
constexpr double kSmoothingReaches = 3.0;  ///< τ's reaches: the average, the dips, the caps
constexpr double kRising = 1.0 + 1e-9;     ///< ṡ rises from one grid point to the next
constexpr double kLookAheadSlack = 1.25;   ///< segments read beyond what the mean length asks
/// m: a chain at least this long has a grid interval a millimetre of it, its segments as many
/// as in any longer chain (plan_time_optimal_chain: FeedPlanOptions::intervals over the chain
/// if more).
const double kGridLength = FeedPlanOptions{}.intervals * 1e-3;
/// s: a cut falls after a segment the motion takes longer than this to pass, so that
/// chain_feed_segments ends a piece exactly at its end (it merges ends closer than 1 µs).
constexpr double kCutTime = 1e-4;
/// s: a window's plan longer than this has come to rest inside it, where no feed but 0 keeps
/// the limits (its pieces, one each 2 ms, would not fit in memory): planned again with a
/// longer look-ahead, or refused with the run's end in the window.
constexpr double kLongestWindow = 1e5;
/// A window starts and ends at rest only on a segment at least this share of its mean length:
/// not in a blend of a few µm between two moves, where a rest can ask for a rest inside.
constexpr double kRestShare = 0.5;
/// The back-off of fastest_within_check: the force headroom lowered by 2 % of the limit per
/// try, the speed headroom by half that, up to four times.
constexpr int kHeadroomTries = 5;
constexpr double kHeadroomStep = 0.02;

/// m: a segment's share of a chain's measure (time_optimal_feed.cpp: XY plus 0.1 m a radian).
double measure(const Segment& s) {
  return path_length(s) + 0.1 * std::abs(s.end.z() - s.start.z());
}

/// The mean path acceleration (m/s² of the chain's measure) of the plan's start from rest to
/// where ṡ first stops rising, and of its end to rest from where ṡ last rose backwards: the
/// lower, or infinity where neither moved.
double least_rest_acceleration(const FeedPlan& plan, double length) {
  const std::vector<FeedSample>& p = plan.points;
  double least = std::numeric_limits<double>::infinity();
  auto mean = [&](double rate, double distance) {
    const double v = rate * length, d = distance * length;
    if (v > 0.0 && d > 0.0) least = std::min(least, v * v / (2.0 * d));
  };
  std::size_t a = 0;
  while (a + 1 < p.size() && p[a + 1].rate > p[a].rate * kRising) ++a;
  mean(p[a].rate, p[a].s - p.front().s);
  std::size_t b = p.size() - 1;
  while (b > 0 && p[b - 1].rate > p[b].rate * kRising) --b;
  mean(p[b].rate, p.back().s - p[b].s);
  return least;
}

/// For each segment of `chain`, the index in `timed` (its chain_feed_segments) of the piece
/// that ends where it ends, exactly, in order; timed.size() where the piece ending there also
/// covers the next segment (one passed in under kCutTime).
std::vector<std::size_t> pieces_ending(const std::vector<Segment>& timed,
                                       const std::vector<Segment>& chain) {
  constexpr std::size_t kMostMerged = 3;  // segments a piece may end past
  std::vector<std::size_t> ends(chain.size(), timed.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < timed.size() && k < chain.size(); ++i)
    for (std::size_t j = k; j < std::min(k + kMostMerged, chain.size()); ++j)
      if (timed[i].end == chain[j].end) {
        ends[j] = i;
        k = j + 1;
        break;
      }
  return ends;
}

/// `source`, each block it gives also kept in `blocks` by its line.
BlockSource keeping(std::shared_ptr<std::map<int, Block>> blocks, BlockSource source) {
  return [blocks = std::move(blocks),
          source = std::move(source)]() -> ProgramResult<std::optional<Block>> {
    ProgramResult<std::optional<Block>> block = source();
    if (block && *block) (*blocks)[(*block)->line] = **block;
    return block;
  };
}

}  // namespace

WindowedFastestPlanner::WindowedFastestPlanner(BlockSource source, const Pose& start,
                                               const ProgramPlanning& planning, LimitCheck limits,
                                               FastestWindowSizes sizes)
    : blocks_(std::make_shared<std::map<int, Block>>()),
      path_(keeping(blocks_, std::move(source)), start, planning, std::nullopt, sizes.path),
      planning_(planning),
      limits_(std::move(limits)),
      sizes_(sizes),
      look_ahead_(std::max<std::size_t>(sizes.context_segments, 1)),
      acceleration_(std::numeric_limits<double>::infinity()),
      end_(start) {
  sizes_.committed_segments = std::max<std::size_t>(sizes_.committed_segments, 1);
}

const WorkOffsets& WindowedFastestPlanner::work_offsets() const { return path_.work_offsets(); }

ProgramResult<bool> WindowedFastestPlanner::pull() {
  while (incoming_.empty()) {
    if (path_.done()) return false;
    const ProgramResult<std::span<const Segment>> part = path_.next();
    if (!part) return part.error();
    for (const Segment& s : *part) {
      const auto block = blocks_->find(s.source_line);
      incoming_.push_back(
          {s, feed_cap_of(s, block == blocks_->end() ? nullptr : &block->second, planning_)});
    }
    // The path's next part starts at its next window's first line: the blocks before the
    // last line seen are capped.
    if (!part->empty())
      blocks_->erase(blocks_->begin(), blocks_->lower_bound(part->back().source_line));
  }
  return true;
}

std::optional<ProgramError> WindowedFastestPlanner::fill_run(std::size_t count) {
  while (run_.size() < count && !run_closed_) {
    const ProgramResult<bool> more = pull();
    if (!more) return more.error();
    if (!*more || !moves_along(incoming_.front().segment)) {  // the run ends before a dwell
      run_closed_ = true;
      break;
    }
    run_.push_back(incoming_.front().segment);
    caps_.push_back(incoming_.front().cap);
    incoming_.pop_front();
    run_closed_ = ends_at_rest(run_.back());
  }
  most_segments_ = std::max(most_segments_, run_.size() + incoming_.size());
  return std::nullopt;
}

ProgramError WindowedFastestPlanner::rest_inside(const FeedPlan& plan) const {
  return {std::max(0, run_.front().source_line), 0,
          "time-optimal feed: the plan of lines " + std::to_string(run_.front().source_line) +
              " to " + std::to_string(run_.back().source_line) + " comes to rest inside a run (" +
              std::to_string(plan.duration) +
              " s); stop the motion there (G61) or blend it wider (G64 P)"};
}

bool WindowedFastestPlanner::rests_well(std::size_t k) const {
  double length = 0.0;
  for (const Segment& s : run_) length += measure(s);
  return measure(run_[k]) >= kRestShare * length / static_cast<double>(run_.size());
}

ProgramResult<std::vector<Segment>> WindowedFastestPlanner::plan_window(FeedPlan& plan) {
  std::vector<FeedCap> caps = caps_;
  lower_caps_near_lower_ones(run_, caps, planning_.path.smoothing_time);
  FeedPlanOptions options = feed_plan_options(limits_.machine, limits_.control, headroom_);
  options.smoothing_time = planning_.path.smoothing_time;
  try {
    plan = plan_time_optimal_chain(limits_.machine, run_, caps, options);
    if (!(plan.duration < kLongestWindow)) return std::vector<Segment>{};  // rests inside
    return chain_feed_segments(run_, plan, planning_.path.smoothing_time);
  } catch (const FeedPlanError& e) {
    return ProgramError{std::max(0, run_.front().source_line), 0,
                        std::string("time-optimal feed: ") + e.what()};
  }
}

WindowedFastestPlanner::Reach WindowedFastestPlanner::context_reach(const FeedPlan& plan) {
  double length = 0.0;
  for (const Segment& s : run_) length += measure(s);
  acceleration_ = std::min(acceleration_, least_rest_acceleration(plan, length));
  double fastest = 0.0;  // v_max
  for (const FeedSample& p : plan.points) fastest = std::max(fastest, p.rate * length);
  if (!(fastest > 0.0) || !std::isfinite(acceleration_)) return {0.0, fastest};
  const double stop = fastest * fastest / (2.0 * acceleration_);
  return {kContextMargin * (stop + kSmoothingReaches * fastest * planning_.path.smoothing_time),
          fastest};
}

PlanVerdict WindowedFastestPlanner::check(const std::vector<Segment>& part,
                                          bool program_end) const {
  std::vector<Segment> checked;
  if (committed_ > 0) checked.push_back(last_);
  checked.insert(checked.end(), part.begin(), part.end());
  PlanCheckOptions options = limits_.options;
  options.start_time = committed_ > 0 ? last_.duration : 0.0;
  options.open_end = !program_end;
  options.first_number = static_cast<int>(committed_) + (committed_ > 0 ? 0 : 1);
  return check_plan(limits_.machine, limits_.control, checked, options);
}

void WindowedFastestPlanner::commit(std::vector<Segment> part, PlanVerdict verdict) {
  if (committed_ > 0 && !part.empty()) part.front().start = end_;  // joined exactly
  // The peaks along the whole program: the largest of its parts'.
  const double speed = std::max(verdict_.peak_drive_speed, verdict.peak_drive_speed);
  const double force = std::max(verdict_.peak_drive_force, verdict.peak_drive_force);
  const double ramp = std::max(verdict_.peak_ramp_force, verdict.peak_ramp_force);
  if (!verdict.ok && verdict_.ok) {
    if (verdict.segment >= 0)
      verdict.segment += static_cast<int>(committed_) - (committed_ > 0 ? 1 : 0);
    verdict_ = std::move(verdict);
  }
  verdict_.peak_drive_speed = speed;
  verdict_.peak_drive_force = force;
  verdict_.peak_ramp_force = ramp;
  out_ = std::move(part);
  committed_ += out_.size();
  for (const Segment& s : out_) duration_ += s.duration;
  if (!out_.empty()) {
    end_ = out_.back().end;
    last_ = out_.back();
  }
}

ProgramResult<std::span<const Segment>> WindowedFastestPlanner::next() {
  out_.clear();
  if (done_) return std::span<const Segment>(out_);
  if (run_.empty()) {
    // What does not move between runs (dwells) as it is.
    std::vector<Segment> still;
    for (;;) {
      const ProgramResult<bool> more = pull();
      if (!more) return more.error();
      if (!*more || moves_along(incoming_.front().segment)) break;
      still.push_back(incoming_.front().segment);
      incoming_.pop_front();
    }
    const bool at_end = incoming_.empty() && path_.done();
    if (!still.empty() || at_end) {
      PlanVerdict verdict = still.empty() && committed_ == 0 ? PlanVerdict{} : check(still, at_end);
      commit(std::move(still), std::move(verdict));
      done_ = at_end;
      if (at_end && committed_ == 0) end_ = path_.end();
      return std::span<const Segment>(out_);
    }
  }
  // The window: a look-ahead that reaches R past a cut the motion ends a piece at.
  FeedPlan plan;
  ProgramResult<std::vector<Segment>> timed = std::vector<Segment>{};
  std::size_t commit_end = 0;
  Reach reach;
  for (int tries = 0;; ++tries) {
    if (auto e = fill_run(commit_from_ + sizes_.committed_segments + look_ahead_)) return *e;
    while (!run_closed_ && !rests_well(run_.size() - 1))
      if (auto e = fill_run(run_.size() + 1)) return *e;
    timed = plan_window(plan);
    if (!timed) return timed.error();
    if (tries > 0) ++replans_;
    if (!(plan.duration < kLongestWindow)) {
      // At rest inside: where the whole run does not, a longer look-ahead does not either.
      if (run_closed_) return rest_inside(plan);
      look_ahead_ *= 2;
      continue;
    }
    reach = context_reach(plan);
    commit_end = run_.size();
    if (run_closed_) break;  // the run's end is in the window: all of it is committed
    // The latest cut, up to committed_segments on, whose look-ahead reaches R: a window
    // whose look-ahead falls short commits less rather than being planned again.
    double length = 0.0;
    for (const Segment& seg : run_) length += measure(seg);
    const std::size_t most = std::min(commit_from_ + sizes_.committed_segments, run_.size());
    double ahead = 0.0;
    for (std::size_t k = most; k < run_.size(); ++k) ahead += measure(run_[k]);
    commit_end = 0;
    for (std::size_t cut = most; cut > commit_from_ && length >= kGridLength;
         ahead += measure(run_[--cut])) {
      if (run_.size() - cut >= sizes_.context_segments && ahead >= reach.distance &&
          measure(run_[cut - 1]) >= kCutTime * reach.fastest) {
        commit_end = cut;
        break;
      }
    }
    // The next windows' look-ahead: at least as many segments as R asks at the window's mean
    // segment length; and where this one commits nothing, at least twice as many.
    const double per_segment = length / static_cast<double>(run_.size());
    const std::size_t asked =
        per_segment > 0.0
            ? static_cast<std::size_t>(kLookAheadSlack * reach.distance / per_segment) + 1
            : std::size_t{0};
    look_ahead_ = std::max({look_ahead_, asked, sizes_.context_segments});
    if (commit_end > commit_from_) break;
    look_ahead_ *= 2;
  }
  const bool run_end = commit_end == run_.size();
  bool program_end = false;
  if (run_end) {
    const ProgramResult<bool> more = pull();
    if (!more) return more.error();
    program_end = !*more;
  }
  // The committed pieces, checked; planned again with less force headroom while the check
  // refuses them for a drive's force or speed.
  for (int attempt = 1;; ++attempt) {
    const std::vector<Segment>& pieces = timed.value();
    const std::vector<std::size_t> ends = pieces_ending(pieces, run_);
    const std::size_t first = commit_from_ == 0 ? 0 : ends[commit_from_ - 1] + 1;
    const std::size_t last = run_end ? pieces.size() : ends[commit_end - 1] + 1;
    if (first > pieces.size() || last > pieces.size() || first > last)
      return ProgramError{run_[commit_from_].source_line, 0,
                          "time-optimal feed: the motion ends no piece where the window is cut "
                          "(a segment passed in under a microsecond); plan the program whole"};
    std::vector<Segment> part(pieces.begin() + static_cast<std::ptrdiff_t>(first),
                              pieces.begin() + static_cast<std::ptrdiff_t>(last));
    PlanVerdict verdict = check(part, program_end);
    const bool at_a_limit =
        verdict.code == PlanRefusal::drive_force || verdict.code == PlanRefusal::drive_speed;
    if (!verdict.ok && at_a_limit && attempt < kHeadroomTries) {
      headroom_.force -= kHeadroomStep;
      headroom_.speed -= kHeadroomStep / 2.0;
      timed = plan_window(plan);
      if (!timed) return timed.error();
      if (!(plan.duration < kLongestWindow)) return rest_inside(plan);
      ++replans_;
      continue;
    }
    commit(std::move(part), std::move(verdict));
    break;
  }
  ++windows_;
  if (run_end) {
    run_.clear();
    caps_.clear();
    commit_from_ = 0;
    run_closed_ = false;
    done_ = program_end;
    return std::span<const Segment>(out_);
  }
  // The next window's lead-in: the latest start that still reaches R.
  std::size_t start = 0;
  double behind = 0.0;
  for (std::size_t k = commit_end; k-- > 0;) {
    behind += measure(run_[k]);
    if (commit_end - k >= sizes_.context_segments && behind >= reach.distance && rests_well(k)) {
      start = k;
      break;
    }
  }
  run_.erase(run_.begin(), run_.begin() + static_cast<std::ptrdiff_t>(start));
  caps_.erase(caps_.begin(), caps_.begin() + static_cast<std::ptrdiff_t>(start));
  commit_from_ = commit_end - start;
  return std::span<const Segment>(out_);
}

}  // namespace archi
