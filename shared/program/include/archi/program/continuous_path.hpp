#pragma once
// A run of feed moves as one continuous path (G64), or each on its own (G61): the corners
// blended within a tolerance and the feed held along the path wherever the limits allow
// (docs/continuous-path.md). Not for the real-time path.
//
//   1. Corners. Where two pieces (lines or arcs) meet at an angle, an arc tangent to both
//      replaces the corner, within the tolerance P of them and using at most half of each
//      (corner_blend.hpp). Where θ turns, it is carried across the corner by its own law
//      (ThetaLaw, segment.hpp): over a window of the blend and, if the blend alone would bend
//      θ too sharply, the parts of the moves next to it, θ is the cubic in S from the first
//      move's dθ/dS to the second's, so θ's rate is continuous at every join at any speed and
//      θ stays within the range of the two moves' C words (a corner where it would not is
//      stopped at). Where the window reaches into the moves (θ's acceleration, not the
//      blend's radius, sets the pace), the corner is blended only if that is faster than a
//      stop there for its two moves (CornerChoice). Tangent joins (directions within kTangentAngle)
//      need no blend; where dθ/dS changes at one, θ is carried across by a window over the two
//      moves' ends alone (the same cubic, here a parabola in S). A near reversal and a corner no
//      tangent arc fits are exact stops.
//   2. Limits per piece: the feed F; in an arc of radius r, √(a r) (the acceleration across
//      the path); where θ bends, the speed at which v² · d²θ/dS² takes half the angular
//      acceleration α; where θ turns, the acceleration along the path within what is left of
//      α for dθ/dS · v̇.
//   3. Feed. Along the arc length S, the fastest speed with |v̇| within each piece's
//      acceleration that stays below each piece's limit (a backward and a forward pass over
//      the pieces), starting and ending at rest; then that speed run through a moving average
//      over the smoothing time T_f, which makes the acceleration continuous (jerk ≤ a / T_f). The
//      average could lift the speed above a lower limit just ahead, so each piece's limit and
//      acceleration are first lowered to the lowest within F·T_f of it: then the averaged speed and
//      acceleration stay within every piece's.
//   4. Segments. The averaged motion S(t) is a cubic between the instants where the
//      acceleration's ramps start or end; cut at those instants and at every piece's end,
//      each part is a Profile::path segment whose quintic law (segment.hpp) reproduces S(t)
//      exactly, so speed and acceleration are continuous at every join.
#include <cstdint>
#include <span>
#include <vector>

#include "archi/config/path_settings.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi {

/// rad: two moves whose directions at the join differ by less than this continue without a
/// blend (the velocity's direction turns by less than a ten-thousandth of the feed).
inline constexpr double kTangentAngle = 1.0e-4;

/// One programmed feed move.
struct PathMove {
  Segment geometry;            ///< line or arc (kind, start, end, center, direction, source_line)
  double feed = 0.0;           ///< m/s along the XY path, > 0
  double blend_tolerance = 0;  ///< m: how far the corner at its END may be cut; 0: stop there
};

/// How a corner is passed where its θ window reaches into the moves (θ's own acceleration,
/// not the blend's radius, setting the pace there).
enum class CornerChoice : std::uint8_t {
  faster,  ///< blended or stopped at, whichever takes less time for its two moves (default)
  blend,   ///< always blended (to compare against)
};

/// The segments of `moves` (joined end to start), from rest to rest. Moves must move in XY.
std::vector<Segment> plan_continuous_path(std::span<const PathMove> moves,
                                          const PathSettings& settings,
                                          CornerChoice choice = CornerChoice::faster);

}  // namespace archi
