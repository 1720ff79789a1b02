#pragma once
// A program at the time-optimal feed (fastest_program.hpp) planned a window of path segments
// at a time, in memory bounded by the window, not by the program. Not for the real-time path.
//
// The programmed path comes from a WindowedPlanner without limits (plan_in_windows.hpp): its
// segments are plan_program()'s, blended corners and stops included. Each run between two
// stops is cut into windows of consecutive path segments [s, e), each planned from rest to
// rest by plan_time_optimal_chain() under the caps of feed_caps.hpp; only its middle, the
// motion along segments [c, c'), is committed. Lead-in [s, c) and look-ahead [c', e) each
// reach a distance R past the committed part so that the window's own rests do not change it,
// and it is then the whole run's plan (tests/program: fastest in windows against whole):
//
//   * TOPP-RA's state x = ṡ² (time_optimal_feed.hpp). Its backward pass builds the sets K_i
//     of states that can still come to rest at the end; the window's end at rest lowers them
//     only where the most the drives can brake from is below what the whole run's K_i allow,
//     that is along the braking curve x_B(w) = 2 a (w_e − w) from the end (w: distance along
//     the chain, a: the least path deceleration the drives give). Where x_B is above the
//     fastest feed the window reaches, v_max² (v in the chain's measure, XY m plus 0.1 m a
//     radian of θ), K_i is the whole run's, and the forward pass, the same greedy choice
//     within the same sets, gives the same feed: so the look-ahead must reach the stopping
//     distance v_max² / (2 a). The lead-in is the same argument forwards: the window's forward
//     pass from rest is at most the whole run's, accelerating at no less than a, and has met it
//     by the acceleration distance v_max² / (2 a).
//   * a is measured on the plans themselves, the lowest seen: the mean deceleration of each
//     window's final braking to rest (from the last point where ṡ stops rising backwards),
//     v_b² / (2 d_b), and the mean acceleration of its start from rest, v_a² / (2 d_a). It
//     is an estimate, not a bound (braking at v_max on a curve leaves less than the mean):
//     the factor 2 on R covers that, and the tests against the whole plan check it (a
//     look-ahead and lead-in without R fail them by up to 0.1 m/s).
//   * the smoothing over τ (chain_feed_segments) reaches back τ in time, the second plan's caps
//     near dips reach τ either side, and the caps' lowering reaches τ · F_max (feed_caps.hpp):
//     3 v_max τ in all.
// So R = 2 (v_max² / (2 a) + 3 v_max τ), v_max the fastest the window's plan runs, and at
// least FastestWindowSizes::context_segments segments; and a window is at least 0.2 m long
// (FeedPlanOptions::intervals mm), so that its grid is the whole run's, one interval a
// millimetre of each segment and at least two. A window commits up to the latest cut whose
// look-ahead reaches R; one that can commit nothing is planned again with more of the run. A window
// starts and ends at rest only on a segment of at least half its mean length, never in a
// blend of a few µm; a window whose plan comes to rest inside it (over 1e5 s) where the
// run goes on is planned again with a longer look-ahead (a rest at its end can ask for one). A
// window is cut only after a segment that the motion takes more than 100 µs to pass, where
// chain_feed_segments always ends a piece; the next window starts from the end of the piece last
// committed, exactly.
//
// Within the drives' limits, each window's committed part is checked as the core checks it
// (open-ended but at the program's end, from the end of the last piece committed). A refusal
// for a drive's force or speed lowers the force headroom as fastest_within_check does, for
// this window and every one after it, and plans the window again, up to four times; a refusal
// still there comes back in verdict(), its segment numbered in the whole program. A run planned
// in one window (a short one) lowers it as the whole does; a longer run planned again at a
// lower headroom than the part of it already committed may then be refused at the join.
#include <cstddef>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "archi/program/plan_in_windows.hpp"
#include "archi/trajectory/time_optimal_feed.hpp"

namespace archi {

struct FastestWindowSizes {
  std::size_t committed_segments = 2048;  ///< path segments committed by a window, at least 1
  std::size_t context_segments = 16;      ///< least lead-in and look-ahead, in path segments
  WindowSizes path;                       ///< the programmed path's windows
};

class WindowedFastestPlanner {
 public:
  /// Plans what `source` gives from the nacelle pose `start` (planning.work_offsets: the core's
  /// table and active system) at the time-optimal feed within `limits`, each part checked.
  WindowedFastestPlanner(BlockSource source, const Pose& start, const ProgramPlanning& planning,
                         LimitCheck limits, FastestWindowSizes sizes = {});

  /// The next window's committed segments (valid until the next call), or the first error of
  /// the program (parse, plan, or a run the feed planner cannot follow), on its line.
  ProgramResult<std::span<const Segment>> next();

  bool done() const { return done_; }  ///< every segment planned and committed
  /// The plan check of the committed part so far: its first refusal, or ok; its peaks are
  /// those of every window checked.
  const PlanVerdict& verdict() const { return verdict_; }
  std::size_t committed() const { return committed_; }             ///< segments committed so far
  double duration() const { return duration_; }                    ///< s of them
  Pose end() const { return end_; }                                ///< where they end
  const WorkOffsets& work_offsets() const;                         ///< in force at the end
  double force_headroom() const { return headroom_.force; }        ///< as the last window planned
  std::size_t windows() const { return windows_; }                 ///< time-optimal windows planned
  int replans() const { return replans_; }                         ///< plans beyond one a window
  std::size_t most_segments() const { return most_segments_; }     ///< path segments held at most
  std::size_t most_blocks() const { return path_.most_blocks(); }  ///< blocks held at most

 private:
  /// A path segment with what its line asks of it.
  struct PathPiece {
    Segment segment;
    FeedCap cap;
  };
  /// Moves path segments into the run until it holds `count` or ends (run_closed_).
  std::optional<ProgramError> fill_run(std::size_t count);
  /// The next path segment into incoming_, planning the path's next window when it is empty;
  /// false after the program's last.
  ProgramResult<bool> pull();
  /// The error of a window whose plan comes to rest inside it (kLongestWindow).
  ProgramError rest_inside(const FeedPlan& plan) const;
  /// run_[k] is long enough for the window to start or end at rest on it (kRestShare).
  bool rests_well(std::size_t k) const;
  /// The window's plan: run_ as one chain within headroom_, its pieces (none where the plan
  /// comes to rest inside it, plan.duration over kLongestWindow).
  ProgramResult<std::vector<Segment>> plan_window(FeedPlan& plan);
  /// How far the lead-in and the look-ahead must reach (R, m of the chain's measure) and the
  /// fastest the window runs (v_max, m/s), from its `plan`; a updated from it.
  struct Reach {
    double distance = 0.0, fastest = 0.0;
  };
  Reach context_reach(const FeedPlan& plan);
  /// The plan check of `part`, which continues last_ (open-ended but at the program's end).
  PlanVerdict check(const std::vector<Segment>& part, bool program_end) const;
  /// Commits `part` into out_ with its check's `verdict`.
  void commit(std::vector<Segment> part, PlanVerdict verdict);

  std::shared_ptr<std::map<int, Block>> blocks_;  ///< read by path_, by line, not yet capped
  WindowedPlanner path_;
  ProgramPlanning planning_;
  LimitCheck limits_;
  FastestWindowSizes sizes_;
  FeedHeadroom headroom_;
  std::deque<PathPiece> incoming_;  ///< planned by path_, not yet in the run
  std::vector<Segment> run_;        ///< the window's chain, from its lead-in on
  std::vector<FeedCap> caps_;
  std::size_t commit_from_ = 0;  ///< index in run_ of the first segment not yet committed
  bool run_closed_ = false;      ///< run_ holds the run's last segment
  std::size_t look_ahead_ = 1;   ///< path segments read beyond the committed ones
  double acceleration_;          ///< m/s²: the least path acceleration seen, a
  bool done_ = false;
  std::vector<Segment> out_;
  Segment last_;  ///< the last segment committed: the next part's check starts at its end
  PlanVerdict verdict_;
  std::size_t committed_ = 0;
  double duration_ = 0.0;
  Pose end_ = Pose::Zero();
  int replans_ = 0;
  std::size_t windows_ = 0;
  std::size_t most_segments_ = 0;
};

}  // namespace archi
