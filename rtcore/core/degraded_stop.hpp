#pragma once
// The degraded stop (docs/design.md "Stops and faults"): whether the three drives left after a
// drive fault can bring the nacelle to rest along its path. The stop is sampled ahead, before
// it starts: every sample's pose must keep the three drives conditioned (|k_f| at least the
// configured least, model/three_drive_statics.hpp), and the forces the unique three-drive
// statics give for the model's wrench of that motion plus every carriage's friction (the
// failed one dragged along) within the drive force limit. Like the plan check, it leaves the
// PD's share out. Real-time: no allocation; a fixed number of samples.
#include "archi/model/machine.hpp"
#include "archi/trajectory/jog.hpp"
#include "archi/trajectory/segment.hpp"
#include "segment_window.hpp"

namespace archi {

/// What a stop on three drives would meet on its way.
struct ThreeDriveStop {
  bool feasible = true;           ///< every sample conditioned and within the force limit
  double min_conditioning = 1.0;  ///< the least |k_f| met
  double peak_force = 0.0;        ///< N: the largest three-drive force met
  double duration = 0.0;          ///< s to rest
  bool past_checked_end = false;  ///< a streamed program's stop would run past what was checked
};

/// The trajectory's stop: trajectory time `t` into segments[index] of `count`, the feed
/// ramping from `feed` to 0 at `rate` (1/s). Drive `failed` (0..3) makes no force.
/// `open_end`: a streamed program goes on after segments[count − 1] but only that far is
/// checked, so a stop that would run past it is not feasible. Real-time.
ThreeDriveStop check_trajectory_stop(const Machine& machine, int failed, double min_conditioning,
                                     SegmentWindow segments, int count, int index, double t,
                                     double feed, double rate, bool open_end = false);

/// The jog's stop: `jog` told to stop and stepped every `dt` until at rest (at most 2 s).
/// Real-time.
ThreeDriveStop check_jog_stop(const Machine& machine, int failed, double min_conditioning, Jog jog,
                              double dt);

}  // namespace archi
