#pragma once
// Building segments (segment.hpp) from what an operator or a program gives: end poses, arc
// centres, durations or speeds. Validates everything; not for the real-time path.
#include <limits>
#include <stdexcept>

#include "archi/trajectory/segment.hpp"

namespace archi {

/// A segment that cannot be built: says which input is wrong and what would be right.
class PathError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Start and end radii of an arc may differ by this much (m), as rounded program coordinates do.
inline constexpr double kArcRadiusTolerance = 1.0e-5;

/// Straight line in x, y from `from` to `to`, θ blended with the same law. `duration` > 0 (s).
/// Throws PathError.
Segment line_segment(const Pose& from, const Pose& to, double duration,
                     Profile profile = Profile::sine_ramp);

/// The paper's move (trajectory/paper_move.hpp) as its one segment.
Segment paper_move_segment();

/// Circular arc about `center` from `from` to `to`; `direction` +1 counter-clockwise (G3),
/// −1 clockwise (G2). `to` at `from`'s place in x, y is a full circle. The radii to `from` and
/// `to` must agree within `radius_tolerance` (m). Throws PathError.
Segment arc_segment(const Pose& from, const Pose& to, const Eigen::Vector2d& center, int direction,
                    double duration, Profile profile = Profile::sine_ramp,
                    double radius_tolerance = kArcRadiusTolerance);

/// Signed angle an arc turns through about its centre (rad): in (0, 2π] counter-clockwise,
/// [−2π, 0) clockwise. Real-time.
double arc_sweep(const Segment& arc);

/// Length of the path of C in x, y (m). Real-time.
double path_length(const Segment& segment);

/// rad: the largest |dθ/ds| along `segment`'s θ law (ThetaLaw), s ∈ [0, 1]: |θ₁ − θ₀| for a
/// linear θ. Real-time.
double theta_slope_bound(const Segment& segment);

/// rad: the largest |d²θ/ds²| along `segment`'s θ law, 0 for a linear θ (the second
/// derivative of a cubic is linear in s: its largest magnitude is at an end). Real-time.
double theta_bend_bound(const Segment& segment);

/// The shortest duration (s) for which `segment`'s path and profile keep the speed of C at or
/// below `peak_speed` (m/s) and |θ̇| at or below `peak_angular_speed` (rad/s); the segment's own
/// duration is ignored. 0 for a segment that does not move. Throws PathError on a limit that
/// is not positive.
double duration_for_speed(const Segment& segment, double peak_speed,
                          double peak_angular_speed = std::numeric_limits<double>::infinity());

}  // namespace archi
