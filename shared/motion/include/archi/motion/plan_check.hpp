#pragma once
// Before anything moves, a motion (one segment or a chain of them) is checked along its whole
// length at fine time steps: workspace, drive speeds J_m ẋ, and the drive forces the model
// predicts (inverse dynamics → distribution under the chosen strategy and preload → friction).
//
// The core follows a trajectory x(τ) at a feed f = dτ/dt that an operator or a stop may
// change at any instant: ẋ = f·x', ẍ = f²·x'' + ḟ·x', with f in [0, f_max] and
// |ḟ| ≤ 1 / feed_ramp_time (pause, resume, feed override, e-stop ramp). So the
// force check holds for every such f and ḟ, not only for the programmed f = 1: the wrench is
// affine in (f², ḟ), each drive's friction lies between none and its full-feed value, and a
// bound on every strategy's peak force is convex in those, so the worst case is at the
// corners of that box (docs/model.md, "Plan check").
// Not real-time: a refusal explains itself in words.
#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "archi/config/control_settings.hpp"
#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi {

enum class PlanRefusal : std::uint8_t {
  none = 0,
  invalid_segment,  ///< not finite, no positive duration, arc radii disagree, unknown law
  discontinuous,    ///< a segment does not start where the previous one ended
  workspace,        ///< a pose on the way is outside the workspace (see archi::check_workspace)
  drive_speed,      ///< a drive would move faster than its limit
  drive_force,      ///< a drive would need more than its force limit
  cancelled,        ///< PlanCheckOptions::cancelled said stop before the end
};

struct PlanVerdict {
  bool ok = true;
  double time = 0.0;         ///< s from the start of the motion where it is refused
  Pose pose = Pose::Zero();  ///< the setpoint there
  int segment = -1;          ///< index of the segment refused, −1 when ok
  /// drive_speed, drive_force: the drive refused (0-based) and what it would need (m/s or N);
  /// −1 and 0 otherwise.
  int drive = -1;
  double demand = 0.0;
  bool under_feed_change = false;  ///< drive_force: only if the feed changed there
  std::string reason;              ///< what is wrong, where, and what to change
  PlanRefusal code = PlanRefusal::none;
  /// Along the whole motion (all of it when ok): the largest predicted drive speed (m/s) and
  /// drive force (N).
  double peak_drive_speed = 0.0;
  double peak_drive_force = 0.0;
  /// The largest drive force a feed change anywhere along the checked part could ask for (N).
  double peak_ramp_force = 0.0;
  /// ok: the highest feed ratio covered: PlanCheckOptions::feed_limit, or the highest passed
  /// up to PlanCheckOptions::highest_feed.
  double feed_limit = 1.0;
};

/// The grid on which a check looks for the highest feed it covers (12.5 %).
inline constexpr double kFeedLimitStep = 0.125;

struct PlanCheckOptions {
  double time_step = 0.0005;  ///< s, at most 0.001: the check samples every step and each end
  /// s into the first segment where the check begins: the part before it has already run
  /// (a strategy change mid-motion checks only the rest). Clamped to the segment.
  double start_time = 0.0;
  /// The motion goes on past its last segment (a streamed program whose next segments are
  /// still to come): the last one need not end at rest. Where the rest never arrives the core
  /// ramps the feed to 0 by the end of what was checked, a feed change this check covers.
  bool open_end = false;
  /// The number a refusal gives motion[0] ("segment 12, t = …"): its place in a longer program.
  int first_number = 1;
  /// f_max: the highest feed ratio covered, 1 (the programmed feed) to kMaxFeedOverride. Drive
  /// speeds, friction and feed changes are checked for every feed up to it.
  double feed_limit = 1.0;
  /// Above feed_limit: also find the highest f_max, up to this in steps of kFeedLimitStep, at
  /// which the motion would pass (PlanVerdict::feed_limit), in the same pass: where a higher
  /// one fails, only the feed-change corners are evaluated again.
  double highest_feed = 0.0;
  /// Asked every few hundred samples; true ends the check with PlanRefusal::cancelled and the
  /// reason it returns in `cancel_reason`. Empty: never cancelled.
  std::function<bool(std::string& cancel_reason)> cancelled;
};

/// Checks `motion` (segments run one after the other) for `machine` under `control`'s strategy,
/// preload and continuity slack, at the programmed feed and under any feed change the core
/// may make (control.feed_ramp_time).
PlanVerdict check_plan(const Machine& machine, const ControlSettings& control,
                       std::span<const Segment> motion, const PlanCheckOptions& options = {});

PlanVerdict check_plan(const Machine& machine, const ControlSettings& control,
                       const Segment& segment, const PlanCheckOptions& options = {});

/// "(950.0 mm, −500.0 mm, 90.00°)": a pose for an operator.
std::string describe_pose(const Pose& x);

}  // namespace archi
