#pragma once
// Plan checks off the real-time path. The loop hands a move or a committed program to the
// planner through a lock-free ring; a non-real-time thread builds the segment and runs
// check_plan (motion/plan_check.hpp) on it, which allocates and takes milliseconds; the
// verdict comes back through another ring and the loop answers the command then.
//
// Every request gets a ticket. The loop may cancel a check (a stop came meanwhile): the check
// ends at its next cancellation point, a few hundred samples later, and its result still comes
// back so that the loop knows the planner no longer reads the program. A check also ends when
// it runs longer than its time limit, and an exception in it becomes a refusal.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>

#include "archi/config/control_settings.hpp"
#include "archi/model/machine.hpp"
#include "archi/protocol/command.hpp"
#include "archi/protocol/spsc_ring.hpp"
#include "archi/protocol/timeouts.hpp"
#include "archi/trajectory/segment.hpp"
#include "segment_window.hpp"

namespace archi {

/// What to check: a `move` (from → to), a `program_commit` (a whole program, its first part, or
/// a streamed batch joining what was checked before it), or a `select_strategy` during a move
/// or a program: the rest of the motion (from `start_time` into its first segment) under the
/// new strategy and preload in `control`.
struct PlanRequest {
  std::uint32_t sequence = 0;            ///< the command being answered
  CommandKind kind = CommandKind::move;  ///< move, program_commit or select_strategy
  Profile profile = Profile::sine_ramp;  ///< move
  Vec3 from{};                           ///< move: the current setpoint (m, m, rad)
  Vec3 to{};                             ///< move: the target
  double duration = 0.0;                 ///< move: s
  /// program_commit, select_strategy: `count` of the loop's segments from segment `first`,
  /// untouched while the check is pending.
  SegmentWindow segments;
  std::int32_t first = 0;
  std::int32_t count = 0;
  /// select_strategy: s into segment `first` where the rest begins; a streamed batch: the
  /// duration of segment `first`, the one before the batch, whose end the batch joins
  double start_time = 0.0;
  /// program_commit, select_strategy: more segments will follow (a streamed program), so
  /// the last one need not end at rest (PlanCheckOptions::open_end)
  bool open_end = false;
  /// select_strategy: the feed the running motion was granted, which the rest must keep; a
  /// streamed batch: the highest feed it is checked up to (the program's so far)
  double feed_limit = 1.0;
  ControlSettings control;   ///< strategy, preload and slack the check predicts forces with
  std::uint64_t ticket = 0;  ///< set by Planner::request
};

struct PlanResult {
  std::uint64_t ticket = 0;  ///< the request's
  std::uint32_t sequence = 0;
  CommandKind kind = CommandKind::move;
  bool ok = false;
  RejectReason reason = RejectReason::none;
  WireSegment segment{};          ///< move: the segment to run
  double peak_drive_speed = 0.0;  ///< m/s
  double peak_drive_force = 0.0;  ///< N
  /// ok: the highest feed override the check covered (1 to kMaxFeedOverride)
  double feed_limit = 1.0;
  bool open_end = false;          ///< program_commit: the request's (more segments follow)
  char text[kTextCapacity] = {};  ///< the refusal, or a short summary of the plan
};

class Planner {
 public:
  explicit Planner(
      const Machine& machine,
      double max_check_time = std::chrono::duration<double>(kPlanCheckTimeLimit).count())
      : machine_(machine), max_check_time_(max_check_time) {}

  /// Loop side. The request's ticket (> 0), or 0 when a check is already queued. Real-time.
  std::uint64_t request(PlanRequest r) noexcept {
    r.ticket = next_ticket_;
    if (!requests_.push(r)) return 0;
    return next_ticket_++;
  }
  /// Loop side: the check with `ticket`, and any earlier one, stops at its next cancellation
  /// point. Real-time.
  void cancel(std::uint64_t ticket) noexcept {
    cancelled_up_to_.store(ticket, std::memory_order_release);
  }
  /// Loop side. Real-time.
  std::optional<PlanResult> result() noexcept { return results_.pop(); }

  /// Service side (not real-time): runs one queued check, if any. true if it did.
  bool serve_once();

  /// The check itself, for the service thread and for tests.
  PlanResult check(const PlanRequest& r) const;

 private:
  Machine machine_;
  double max_check_time_;
  std::uint64_t next_ticket_ = 1;  ///< loop side only
  std::atomic<std::uint64_t> cancelled_up_to_{0};
  SpscRing<PlanRequest, 4> requests_;
  SpscRing<PlanResult, 4> results_;
};

}  // namespace archi
