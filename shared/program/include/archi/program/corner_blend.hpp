#pragma once
// The blend of one corner of a continuous path (docs/continuous-path.md, "Corners"): an arc
// tangent to the two pieces that meet there (lines or arcs), within a tolerance of them and
// taking at most half of each. Not for the real-time path.
//
//   Two lines meeting at an angle φ: the arc of radius r tangent to both has its midpoint
//   r (1/cos(φ/2) − 1) from the corner, its farthest point from the lines, so
//   r = min(P / (1/cos(φ/2) − 1), min(L₁, L₂) / (2 tan(φ/2))) exactly.
//   A line or an arc with an arc: the fillet construction. The centre of an arc of radius ρ
//   tangent to a piece lies on the piece's offset by ρ towards the turn (a parallel line, or a
//   concentric circle of radius R ∓ ρ); the centre is where the two offsets meet nearest the
//   corner and the tangent points are its feet on the pieces. Its distance from the pieces is
//   measured along it (a distance is 1-Lipschitz, so the largest sampled distance plus half
//   the sample spacing bounds it everywhere), and ρ is the largest that keeps it within P and
//   the cuts within half of each piece (a bisection on ρ).
#include <optional>

#include "archi/trajectory/segment.hpp"

namespace archi {

/// rad: a corner sharper than this (a near reversal) is not blended but stopped at.
inline constexpr double kMaxBlendTurn = 0.9 * kPi;

/// A corner's blend: the arc that replaces the end of the piece before it and the start of the
/// piece after it.
struct CornerBlend {
  Segment arc;              ///< from the cut on `before` to the cut on `after`, θ of both
  double cut_before = 0.0;  ///< m of `before` it replaces (at its end)
  double cut_after = 0.0;   ///< m of `after` it replaces (at its start)
  double radius = 0.0;      ///< m
};

/// The blend of the corner where `before` (of length `before_length`) ends and `after` starts,
/// turning by `turn` (rad, signed, counter-clockwise positive: the angle between their
/// directions there), at most `tolerance` (m) from both. nullopt where none fits: a near
/// reversal (|turn| > kMaxBlendTurn) or no tangent arc within the tolerance and the halves.
std::optional<CornerBlend> blend_corner(const Segment& before, double before_length,
                                        const Segment& after, double after_length, double turn,
                                        double tolerance);

/// Unit direction of travel in x, y at the start (or, `at_end`, the end) of a line or arc.
Eigen::Vector2d travel_direction(const Segment& piece, bool at_end);

/// m: the distance from `point` to the line or arc `piece` (to its nearest end where the
/// point's foot falls outside it).
double distance_to_piece(const Segment& piece, const Eigen::Vector2d& point);

}  // namespace archi
