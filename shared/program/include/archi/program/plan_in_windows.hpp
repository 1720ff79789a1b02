#pragma once
// A program of any length planned a window of blocks at a time, in memory bounded by the
// window, not by the program. Not for the real-time path.
//
// A window is consecutive blocks [s, e) planned together by plan_program_part from the
// junction where block s starts; only its middle, the lines of blocks [c, c'), is committed.
// The part before (the lead-in) and the part after (the look-ahead) each reach far enough
// that the window's own start and end at rest do not change the committed part, so that its
// segments are those of the whole program planned at once (tests/program: windowed against
// whole):
//   * the feed's look-ahead to rest: the stopping distance v² / (2 a) at the fastest feed of
//     the window (its backward and forward passes, continuous_path.hpp, step 3), with a the
//     path acceleration lowered where θ turns to what the angular acceleration leaves for
//     dθ/dS · v̇ (step 2);
//   * twice the smoothing's reach v · T_f (the moving average, and the limits lowered within
//     F · T_f of a slower piece);
//   * and at least WindowSizes::context_blocks blocks (a corner's blend and its θ window take
//     from the moves on both sides of it).
// Both distances are doubled, and measured along the programmed points (chords: no longer
// than the path). The next window starts at the junction of the block where its lead-in
// begins (pose, programmed pose, work offsets: PlanJunction; each block carries its modes),
// the lines already committed keeping the feed scales they were committed with.
//
// Within the drives' limits (LimitCheck), each window as plan_within_limits plans a program:
// its first plan gives the drive-speed scales of its uncommitted lines, its committed part is
// checked (open-ended, the last excepted: more follows), and a refusal slows the uncommitted
// lines near it and plans the window again. A refusal that is still there after
// kMostLimitReplans comes back in verdict(), its segment numbered in the whole program.
#include <cstddef>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "archi/config/control_settings.hpp"
#include "archi/model/machine.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/program/program_source.hpp"

namespace archi {

struct WindowSizes {
  std::size_t committed_blocks = 2048;  ///< blocks committed by a window (W), at least 1
  std::size_t context_blocks = 16;      ///< least lead-in and look-ahead, in blocks
};

/// The plan check each window's committed part passes.
struct LimitCheck {
  Machine machine;
  ControlSettings control;
  PlanCheckOptions options;  ///< open_end and first_number are set per window
};

class WindowedPlanner {
 public:
  /// Plans what `source` gives from the nacelle pose `start` (planning.work_offsets: the core's
  /// table and active system), checked against `limits` where given.
  WindowedPlanner(BlockSource source, const Pose& start, ProgramPlanning planning,
                  std::optional<LimitCheck> limits, WindowSizes sizes = {});

  /// The next window's committed segments (valid until the next call; none where its lines
  /// move nothing), or the first error of the program (parse or plan), on its line.
  ProgramResult<std::span<const Segment>> next();

  bool done() const { return done_; }  ///< every block planned and committed
  /// The plan check of the committed part so far: its first refusal, or ok; its peaks are
  /// those of every window checked.
  const PlanVerdict& verdict() const { return verdict_; }
  std::size_t committed() const { return committed_; }          ///< segments committed so far
  double duration() const { return duration_; }                 ///< s of them
  Pose end() const { return end_; }                             ///< where they end
  const WorkOffsets& work_offsets() const { return offsets_; }  ///< in force at the end
  int replans() const { return replans_; }                      ///< plans beyond one a window
  std::size_t windows() const { return windows_; }
  std::size_t most_blocks() const { return most_blocks_; }  ///< the most held at once

 private:
  /// Reads blocks until `count` are held or the program ends.
  std::optional<ProgramError> read_until(std::size_t count);
  /// m: how far the lead-in and the look-ahead must reach, for the window planned as `part`.
  double context_distance(const PlannedPart& part) const;
  /// The window, first planned as `part` with planning_, planned with the lines' feed scales
  /// and checked where limits are given, committing blocks [commit_from_, commit_end): the
  /// committed part's first and last (exclusive) segment in it.
  ProgramResult<PlannedPart> plan_window(ProgramResult<PlannedPart> part, std::size_t commit_end,
                                         std::size_t& first, std::size_t& last);

  BlockSource source_;
  ProgramPlanning planning_;  ///< as given: its feed scales are the first plan's
  std::optional<LimitCheck> limits_;
  WindowSizes sizes_;
  std::vector<Block> blocks_;    ///< the window's, from its lead-in on
  PlanJunction first_;           ///< where blocks_.front() starts
  std::size_t commit_from_ = 0;  ///< index in blocks_ of the first block not yet committed
  /// Blocks read beyond the committed ones: raised while they reach less than the context
  /// distance (to what the window's mean block length asks for), then kept for the windows
  /// after.
  std::size_t look_ahead_ = 1;
  bool source_done_ = false;
  bool done_ = false;
  std::map<int, double> scales_;  ///< feed scales of the committed lines still in the window
  std::vector<Segment> out_;
  Segment last_;  ///< the last segment committed: the next window's check starts at its end
  PlanVerdict verdict_;
  std::size_t committed_ = 0;
  double duration_ = 0.0;
  Pose end_ = Pose::Zero();
  WorkOffsets offsets_{};
  int replans_ = 0;
  std::size_t windows_ = 0;
  std::size_t most_blocks_ = 0;
};

}  // namespace archi
