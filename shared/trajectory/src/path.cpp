#include "archi/trajectory/path.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "archi/trajectory/paper_move.hpp"
#include "archi/trajectory/profile.hpp"

namespace archi {
namespace {

std::string mm_deg(const Pose& x) {
  std::ostringstream out;
  out << "(" << x.x() * 1e3 << " mm, " << x.y() * 1e3 << " mm, " << degrees(x.z()) << "°)";
  return out.str();
}

void check_common(const Pose& from, const Pose& to, double duration, Profile profile) {
  if (!from.allFinite()) throw PathError("segment start " + mm_deg(from) + " is not finite");
  if (!to.allFinite()) throw PathError("segment end " + mm_deg(to) + " is not finite");
  if (!(std::isfinite(duration) && duration > 0.0)) {
    std::ostringstream msg;
    msg << "segment duration " << duration << " s: it must be a positive number of seconds";
    throw PathError(msg.str());
  }
  if (profile != Profile::sine_ramp && profile != Profile::quintic && profile != Profile::path)
    throw PathError("unknown time law (expected sine-ramp, quintic or path)");
}

}  // namespace

Segment line_segment(const Pose& from, const Pose& to, double duration, Profile profile) {
  check_common(from, to, duration, profile);
  Segment seg;
  seg.kind = SegmentKind::line;
  seg.profile = profile;
  seg.start = from;
  seg.end = to;
  seg.duration = duration;
  return seg;
}

Segment paper_move_segment() {
  return line_segment(kPaperMoveStart, kPaperMoveEnd, kPaperMoveDuration, kPaperMoveProfile);
}

Segment arc_segment(const Pose& from, const Pose& to, const Eigen::Vector2d& center, int direction,
                    double duration, Profile profile, double radius_tolerance) {
  check_common(from, to, duration, profile);
  if (!center.allFinite()) throw PathError("arc centre is not finite");
  if (direction != 1 && direction != -1)
    throw PathError("arc direction must be +1 (counter-clockwise, G3) or -1 (clockwise, G2)");
  const double r0 = (from.head<2>() - center).norm(), r1 = (to.head<2>() - center).norm();
  if (!(r0 > radius_tolerance))
    throw PathError(
        "arc centre is at the start point: the radius is zero; give a centre away "
        "from the start");
  if (std::abs(r1 - r0) > radius_tolerance) {
    std::ostringstream msg;
    msg << "arc radii differ: " << r0 * 1e3 << " mm to the start, " << r1 * 1e3
        << " mm to the end (tolerance " << radius_tolerance * 1e3
        << " mm); the end is not on the circle about the centre";
    throw PathError(msg.str());
  }
  Segment seg;
  seg.kind = SegmentKind::arc;
  seg.profile = profile;
  seg.start = from;
  seg.end = to;
  seg.center = center;
  seg.direction = static_cast<std::int8_t>(direction);
  seg.duration = duration;
  return seg;
}

double arc_sweep(const Segment& arc) {
  const Eigen::Vector2d a = arc.start.head<2>() - arc.center, b = arc.end.head<2>() - arc.center;
  // Angle from a to b in (−π, π], then moved onto the arc's direction.
  double sweep = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
  constexpr double kFullCircle = 1e-9;  // rad: end back at the start
  if (arc.direction > 0) {
    if (sweep < kFullCircle) sweep += 2.0 * kPi;
  } else if (sweep > -kFullCircle) {
    sweep -= 2.0 * kPi;
  }
  return sweep;
}

double path_length(const Segment& segment) {
  if (segment.kind == SegmentKind::line)
    return (segment.end.head<2>() - segment.start.head<2>()).norm();
  // The radii agree within the tolerance: the mean radius times the sweep.
  const double r0 = (segment.start.head<2>() - segment.center).norm();
  const double r1 = (segment.end.head<2>() - segment.center).norm();
  return 0.5 * (r0 + r1) * std::abs(arc_sweep(segment));
}

double theta_slope_bound(const Segment& segment) {
  const double b0 = segment.theta.bend_in, b1 = segment.theta.bend_out;
  const double delta = segment.end.z() - segment.start.z();
  // dθ/ds = (Δθ + b₀) − (4b₀ + 2b₁) s + 3 (b₀ + b₁) s²: its ends and, inside, its vertex.
  const double c0 = delta + b0, c1 = -(4.0 * b0 + 2.0 * b1), c2 = 3.0 * (b0 + b1);
  double bound = std::max(std::abs(c0), std::abs(c0 + c1 + c2));
  if (c2 != 0.0) {
    const double vertex = -c1 / (2.0 * c2);
    if (vertex > 0.0 && vertex < 1.0)
      bound = std::max(bound, std::abs(c0 + vertex * (c1 + vertex * c2)));
  }
  return bound;
}

double theta_bend_bound(const Segment& segment) {
  const double b0 = segment.theta.bend_in, b1 = segment.theta.bend_out;
  return std::max(std::abs(4.0 * b0 + 2.0 * b1), std::abs(2.0 * b0 + 4.0 * b1));
}

double duration_for_speed(const Segment& segment, double peak_speed, double peak_angular_speed) {
  if (!(peak_speed > 0.0)) throw PathError("peak speed must be positive (m/s)");
  if (!(peak_angular_speed > 0.0)) throw PathError("peak angular speed must be positive (rad/s)");
  // The speed along the path peaks where ds/dτ does: v = |dp/ds| peak_rate / T.
  double dp_ds = path_length(segment);
  if (segment.kind == SegmentKind::arc) {
    const double r0 = (segment.start.head<2>() - segment.center).norm();
    const double r1 = (segment.end.head<2>() - segment.center).norm();
    dp_ds = std::hypot(r1 - r0, std::max(r0, r1) * arc_sweep(segment));
  }
  const double rate = peak_rate(segment.profile);
  const double turn = theta_slope_bound(segment);
  return std::max(rate * dp_ds / peak_speed, rate * turn / peak_angular_speed);
}

}  // namespace archi
