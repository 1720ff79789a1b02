#pragma once
// A move or program being followed (docs/design.md "Real-time core"): its checked segments,
// where along them, and the feed, which ramps toward its target at the rate it is given. A
// streamed program that runs dry ramps to a hold at the end of its checked segments
// (starvation_ramp) until the next batch extends it. The core decides the targets: the
// operator's feed, 0 for a pause or a stop, a single block's end.
#include "archi/trajectory/segment.hpp"
#include "planner.hpp"
#include "segment_window.hpp"

namespace archi {

struct TrajectoryFollower {
  TrajectoryFollower() = default;
  /// Follows `count` checked segments of `segments` from their start, at `feed` (its target
  /// too), covered by a plan check up to `feed_limit`; `streaming`: more segments are to come
  /// after them. Real-time.
  TrajectoryFollower(SegmentWindow segments, int count, bool program, double feed_limit,
                     double feed, bool streaming);

  /// One tick of `dt` s: the feed moves toward feed_target by at most `ramp_rate`·dt, then
  /// trajectory time at the mean feed. Past the last checked segment: done(), at rest at its
  /// end. A streamed program holds at that end instead, until extend(). Real-time.
  Setpoint advance(double dt, double ramp_rate);

  /// The feed's ramp to a hold at the end of the checked segments of a streamed program, once
  /// it is within the distance the ramp needs at `rate` (1/s): the rate it takes (feed_target
  /// is then 0), or 0 when the program is not starving. `ran_dry`: it started starving this
  /// tick. Real-time.
  double starvation_ramp(double dt, double rate, bool& ran_dry);

  /// A streamed batch passed its check: the motion may go on to segment `checked` − 1, at most
  /// at `limit` (feed_limit lowered to it, and the target to `feed_override` within it), and
  /// `more` follow. true if it was starving: the hold at the old end is over. Real-time.
  bool extend(int checked, double limit, bool more, double feed_override);

  /// program_pause: the feed ramps to 0 along the path. Real-time.
  void pause() { feed_target = 0.0; }
  /// program_resume at `feed`; a single block stop releases its block end: the next block
  /// runs. Real-time.
  void resume(double feed);
  /// A controlled stop: the feed ramps to 0 at the full rate, not to a single block's end.
  /// Real-time.
  void stop() {
    feed_target = 0.0;
    block_stop = false;
  }

  /// The plan check of the rest of the motion, from the current segment and time, that a
  /// strategy change during it (command `sequence`) asks for: at the feed it was granted,
  /// open-ended if it streams. Real-time.
  [[nodiscard]] PlanRequest rest_request(std::uint32_t sequence) const;

  /// The motion ran to the end of its last checked segment.
  [[nodiscard]] bool done() const { return index >= count; }
  /// The segment an operator sees running: a single block stop that came to rest exactly
  /// where its block ends (index already past it) is still after that block.
  [[nodiscard]] int running_segment() const {
    return block_stop && index >= stop_at && stop_at > 0 ? stop_at - 1 : index;
  }
  /// Trajectory time to the end of the block (s).
  [[nodiscard]] double to_block_end() const { return segments[index].duration - t + block_rest; }
  /// Trajectory time to the end of the checked segments (s).
  [[nodiscard]] double to_checked_end() const {
    return segments[index].duration - t + checked_rest;
  }

  SegmentWindow segments;
  int count = 0;  ///< segments checked: the motion runs to the end of segments[count − 1]
  int index = 0;
  double t = 0.0;     ///< s into segments[index] (trajectory time)
  double feed = 1.0;  ///< current rate of trajectory time
  double feed_target = 1.0;
  bool program = false;
  double feed_limit = 1.0;  ///< the highest feed its plan check covered (PlanResult)
  // A streamed program: more segments are to come after segments[count − 1]. The duration
  // of the checked segments after segments[index]; starving: the feed ramps to 0 by the end
  // of what is checked, where it holds until the next batch is.
  bool streaming = false;
  double checked_rest = 0.0;
  bool starving = false;
  // The block (source line) segments[index] belongs to: the first segment after it, and the
  // duration of its segments after segments[index].
  int block_end = 0;
  double block_rest = 0.0;
  bool block_stop = false;      ///< single block: ramping to rest at stop_at, or there
  int stop_at = -1;             ///< single block: the block end it stops at
  int released_block_end = -1;  ///< single block: resumed at this block end, run past it

 private:
  /// After index changed: block_end and block_rest. Real-time (the segments of one block).
  void find_block();
};

}  // namespace archi
