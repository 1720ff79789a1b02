#pragma once
// Where a planned path passes near a workspace limit (model/workspace.hpp: workspace_slack and
// near_limit, with the configuration's [workspace] near_* margins), for the backplot and the
// Move tab's preview: the stretches of path within a margin, each with the limit nearest at
// its nearest point, in words.
#include <QString>
#include <cstddef>
#include <span>
#include <vector>

#include "archi/model/machine.hpp"
#include "archi/model/workspace.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi::console {

/// Consecutive points of a path within the margin of a limit, and the point after them (so
/// that a stretch of one point is still drawn as a piece of path).
struct NearStretch {
  std::vector<Pose> points;
  NearLimit limit =
      NearLimit::none;  ///< at the nearest point: the slack that used most of its margin
  double used = 0.0;    ///< there: 1 − slack / margin (1: at the limit)
  QString what;         ///< there: "drive 2 5.0 mm from the end of its stroke"
  int line = 0;         ///< there: the program line (0 for a move)
};

/// The most stretches the Program tab keeps of a program (keep_nearest): the rest are counted.
inline constexpr std::size_t kMostNearStretches = 64;
/// The most points a stretch keeps: a longer one keeps every other point (the band drawn
/// coarser), so that a path along a limit holds no more whatever its length.
inline constexpr std::size_t kMostStretchPoints = 4096;

/// The stretches of `path` (poses in order) within `margin` of a limit of `machine`.
std::vector<NearStretch> near_stretches(const Machine& machine, const WorkspaceMargin& margin,
                                        std::span<const Pose> path);

/// The same along a program's planned segments, each sampled at least every `step_m` of C's
/// path and every `step_rad` of θ, its ends included.
std::vector<NearStretch> near_stretches(const Machine& machine, const WorkspaceMargin& margin,
                                        std::span<const Segment> segments, double step_m = 0.001,
                                        double step_rad = 0.01);

/// Keeps the `most` stretches of `stretches` that come nearest their limit (the largest `used`),
/// in path order: how many it dropped.
std::size_t keep_nearest(std::vector<NearStretch>& stretches,
                         std::size_t most = kMostNearStretches);

/// The stretch that comes nearest its limit (the largest `used`), or nullptr.
const NearStretch* nearest(const std::vector<NearStretch>& stretches);

}  // namespace archi::console
