#include "archi/trajectory/sample.hpp"

#include <algorithm>
#include <cmath>

#include "archi/trajectory/path.hpp"
#include "archi/trajectory/profile.hpp"

namespace archi {
namespace {

// A point p(s) of the path of C and its derivatives with respect to s.
struct PathPoint {
  Eigen::Vector2d p, dp, ddp;
};

PathPoint line_point(const Segment& seg, double s) {
  const Eigen::Vector2d delta = seg.end.head<2>() - seg.start.head<2>();
  return {seg.start.head<2>() + s * delta, delta, Eigen::Vector2d::Zero()};
}

// p(s) = c + r(s) e(φ(s)), φ = φ0 + s Δφ, r = r0 + s (r1 − r0), e = (cos φ, sin φ).
PathPoint arc_point(const Segment& seg, double s) {
  const Eigen::Vector2d r0v = seg.start.head<2>() - seg.center;
  const double r0 = r0v.norm();
  const double r1 = (seg.end.head<2>() - seg.center).norm();
  const double sweep = arc_sweep(seg);
  const double phi = std::atan2(r0v.y(), r0v.x()) + s * sweep;
  const double r = r0 + s * (r1 - r0), dr = r1 - r0;
  const Eigen::Vector2d e(std::cos(phi), std::sin(phi)), e_perp(-e.y(), e.x());
  return {seg.center + r * e, dr * e + r * sweep * e_perp,
          2.0 * dr * sweep * e_perp - r * sweep * sweep * e};
}

PathPoint path_point(const Segment& seg, double s) {
  return seg.kind == SegmentKind::arc ? arc_point(seg, s) : line_point(seg, s);
}

// θ(s) and its derivatives with respect to s (ThetaLaw, segment.hpp): the line
// θ₀ + s Δθ plus the bends' Hermite terms, which are exactly zero when there is no bend.
struct ThetaPoint {
  double theta, dtheta, ddtheta;
};

ThetaPoint theta_point(const Segment& seg, double s) {
  const double b0 = seg.theta.bend_in, b1 = seg.theta.bend_out;
  const double delta = seg.end.z() - seg.start.z(), u = 1.0 - s;
  return {seg.start.z() + s * delta + (b0 * s * u * u - b1 * s * s * u),
          delta + (b0 * u * (1.0 - 3.0 * s) + b1 * s * (3.0 * s - 2.0)),
          b0 * (6.0 * s - 4.0) + b1 * (6.0 * s - 2.0)};
}

}  // namespace

Pose pose_along(const Segment& segment, double s) { return derivatives_along(segment, s).pose; }

PathDerivatives derivatives_along(const Segment& segment, double s) {
  const PathPoint path = path_point(segment, s);
  const ThetaPoint theta = theta_point(segment, s);
  PathDerivatives out;
  out.pose << path.p, theta.theta;
  out.first << path.dp, theta.dtheta;
  out.second << path.ddp, theta.ddtheta;
  return out;
}

Setpoint sample(const Segment& segment, double t) {
  const double duration = segment.duration;
  if (!(duration > 0.0)) return Setpoint{segment.end, PoseRate::Zero(), PoseRate::Zero()};
  const ProfilePoint law = evaluate(segment.profile, t / duration, segment.law);
  const double sd = law.ds / duration, sdd = law.dds / (duration * duration);
  const double s = law.s;
  const PathPoint path = path_point(segment, s);
  const ThetaPoint theta = theta_point(segment, s);
  Setpoint out;
  out.pose << path.p, theta.theta;
  out.velocity << path.dp * sd, theta.dtheta * sd;
  out.acceleration << path.ddp * sd * sd + path.dp * sdd,
      theta.ddtheta * sd * sd + theta.dtheta * sdd;
  // The law ends exactly at s = 1; land on the programmed end, not on its rounding.
  if (law.s >= 1.0) out.pose = segment.end;
  return out;
}

}  // namespace archi
