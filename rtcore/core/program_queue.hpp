#pragma once
// The program the core holds (docs/design.md "Real-time core"): a ring of kProgramCapacity segments
// (SegmentWindow). A program longer than the ring streams: it is committed in batches, each
// checked against the end of the one before, while the running segment frees the slots behind
// it. The queue keeps the segments, how many were received and checked, whether more follow,
// the times a run went dry, and the program's state from loading to its run's end; Core
// follows the segments (TrajectoryFollower) and asks the checks. Real-time: no allocation, no
// lock; the ring is a member.
#include <array>
#include <cstdint>
#include <optional>

#include "archi/protocol/command.hpp"
#include "archi/protocol/core_state.hpp"
#include "archi/protocol/status.hpp"
#include "archi/trajectory/segment.hpp"
#include "plan_exchange.hpp"
#include "segment_window.hpp"

namespace archi {

class ProgramQueue {
 public:
  static constexpr int kCapacity = static_cast<int>(kProgramCapacity);

  /// program_begin: an empty program being loaded (a previous one is dropped).
  void begin();
  /// program_segment: `s` after the segments received, in the slot of the segment
  /// kCapacity before it (free_slots() says whether that one is still kept).
  void append(const Segment& s);
  /// The batch being loaded passed its check, in `context`, at most at `feed_limit`, and
  /// `more` segments follow: a first part makes the program ready; a later batch extends it
  /// (its feed limit can only go down, the context stays the first part's).
  void check_passed(double feed_limit, bool more, const MotionContext& context);
  /// The batch being loaded is dropped (refused or cancelled): a first part leaves no
  /// program; a later batch leaves what was checked before, which runs on to its end.
  void drop_batch();
  /// A program loading or ready is unloaded (its plan no longer holds), not one that runs:
  /// true if one was.
  bool unload_unstarted();

  void start();   ///< program_start: the run begins, its dry spells counted from none
  void pause();   ///< program_pause, or single block at a block's end
  void resume();  ///< program_resume
  /// The run has gone dry: one more dry spell.
  void ran_dry() { ++starved_; }
  /// The run ended (at its end, stopped, or a fault): a program the ring still holds whole
  /// stays ready to run again; one that streamed no longer has its first segments (or not yet
  /// its last ones) and is unloaded: true then. Nothing if no run was under way.
  bool run_ended();

  /// The plan check program_commit `sequence` asks for, `more` segments to follow: a first
  /// part whole, up to the highest feed override; a later batch with the checked segment it
  /// joins, whose end alone is sampled again, at most at the feed the program already runs at
  /// (a lower one lowers it). Real-time.
  [[nodiscard]] PlanRequest commit_request(std::uint32_t sequence, bool more) const;

  /// The oldest segment the core must keep: the one followed (`followed`, while a run is
  /// under way), or if older the first one a pending check reads (`checking_from`). Slots
  /// before it may take new segments.
  [[nodiscard]] int oldest_kept(std::optional<int> followed,
                                std::optional<int> checking_from) const;
  /// The slots a new segment may take while segments from `oldest_kept` on are kept.
  [[nodiscard]] int free_slots(int oldest_kept) const { return kCapacity - (count_ - oldest_kept); }

  ProgramState state() const { return state_; }
  bool loading() const { return state_ == ProgramState::loading; }
  /// Running or paused: a run has started and not ended.
  bool under_way() const {
    return state_ == ProgramState::running || state_ == ProgramState::paused;
  }
  /// Segments received since begin().
  int count() const { return count_; }
  /// Of these, checked: the rest is the batch being loaded.
  int checked() const { return checked_; }
  /// The last commit said more segments follow.
  bool more() const { return more_; }
  /// s: the durations of the batch being loaded, added up.
  double motion() const { return motion_; }
  /// Times the run went dry since start().
  std::uint32_t starved() const { return starved_; }
  /// The highest feed the checks covered (PlanResult::feed_limit).
  double feed_limit() const { return feed_limit_; }
  /// What the first part was checked in.
  const MotionContext& context() const { return context_; }
  SegmentWindow window() const { return SegmentWindow{slots_.data(), kCapacity}; }
  const Pose& start_pose() const { return slots_[0].start; }

  /// The status's program fields: state, segments, checked, more, dry spells, capacity.
  void fill_status(StatusSnapshot& st) const;

 private:
  std::array<Segment, kProgramCapacity> slots_{};
  int count_ = 0;
  int checked_ = 0;
  bool more_ = false;
  std::uint32_t starved_ = 0;
  ProgramState state_ = ProgramState::empty;
  double motion_ = 0.0;
  MotionContext context_;
  double feed_limit_ = 1.0;
};

}  // namespace archi
