#include "archi/program/corner_blend.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

/// Largest spacing of the samples of a blend whose distance is measured, as a share of the
/// tolerance: the distance between samples exceeds the sampled one by at most half of it.
constexpr double kSampleSpacing = 0.125;
constexpr int kMaxSamples = 4096;
/// The radius is bisected to this share of itself: the blend's distance, about proportional
/// to ρ, is then within 0.1 % of the largest that P allows.
constexpr double kRadiusPrecision = 1.0e-3;
constexpr int kBracketSteps = 30;  ///< doublings or halvings of the lines' radius (10⁹)

Eigen::Vector2d perpendicular(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// A piece's offset by ρ towards side σ (+1 left of travel): a line through `point` along
/// `direction`, or a circle about `center` of radius `radius`.
struct Offset {
  bool circle = false;
  Eigen::Vector2d point = Eigen::Vector2d::Zero(), direction = Eigen::Vector2d::Zero();
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
};

/// An arc's radius at its start or (`at_end`) its end: they differ by up to
/// kArcRadiusTolerance in a program, and the blend meets the arc's circle at the corner's end.
double radius_at(const Segment& arc, bool at_end) {
  return ((at_end ? arc.end : arc.start).head<2>() - arc.center).norm();
}

/// The offset of `piece` by ρ to side σ; an arc's radius R (at the corner, `at_end` or its
/// start) becomes R − ρ on its centre's side (σ = its direction) and R + ρ on the other.
/// nullopt: ρ ≥ R on the centre's side.
std::optional<Offset> offset_of(const Segment& piece, bool at_end, int side, double rho) {
  Offset o;
  if (piece.kind == SegmentKind::line) {
    o.direction = travel_direction(piece, false);
    o.point = piece.start.head<2>() + side * rho * perpendicular(o.direction);
    return o;
  }
  o.circle = true;
  o.center = piece.center;
  o.radius = radius_at(piece, at_end) - side * piece.direction * rho;
  if (!(o.radius > 0.0)) return std::nullopt;
  return o;
}

/// Where two offsets meet nearest `corner` (not both lines: that corner is solved exactly).
std::optional<Eigen::Vector2d> meet(const Offset& a, const Offset& b,
                                    const Eigen::Vector2d& corner) {
  std::vector<Eigen::Vector2d> found;
  if (a.circle != b.circle) {
    // Line p + t d against |x − c| = R: t² + 2 t d·(p − c) + |p − c|² − R² = 0.
    const Offset& line = a.circle ? b : a;
    const Offset& circle = a.circle ? a : b;
    const Eigen::Vector2d w = line.point - circle.center;
    const double half_b = line.direction.dot(w);
    const double disc = half_b * half_b - (w.squaredNorm() - circle.radius * circle.radius);
    if (disc < 0.0) return std::nullopt;
    for (const double t : {-half_b - std::sqrt(disc), -half_b + std::sqrt(disc)})
      found.push_back(line.point + t * line.direction);
  } else {
    // Two circles: along the line of centres at x = (d² + R_a² − R_b²) / 2d, ± h across it.
    const Eigen::Vector2d axis = b.center - a.center;
    const double d = axis.norm();
    if (!(d > 0.0)) return std::nullopt;
    const double x = (d * d + a.radius * a.radius - b.radius * b.radius) / (2.0 * d);
    const double h2 = a.radius * a.radius - x * x;
    if (h2 < 0.0) return std::nullopt;
    const Eigen::Vector2d u = axis / d;
    for (const double sign : {-1.0, 1.0})
      found.push_back(a.center + x * u + sign * std::sqrt(h2) * perpendicular(u));
  }
  return *std::min_element(found.begin(), found.end(),
                           [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
                             return (p - corner).squaredNorm() < (q - corner).squaredNorm();
                           });
}

/// The foot of `point` on `piece`'s line, or on its circle of the radius at the corner.
Eigen::Vector2d foot(const Segment& piece, bool at_end, const Eigen::Vector2d& point) {
  if (piece.kind == SegmentKind::line) {
    const Eigen::Vector2d d = travel_direction(piece, false);
    return piece.start.head<2>() + (point - piece.start.head<2>()).dot(d) * d;
  }
  return piece.center + radius_at(piece, at_end) * (point - piece.center).normalized();
}

/// The part of `piece` from `from` to `to` (points on it), θ as along the piece.
Segment part_between(const Segment& piece, const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  Segment part = piece;
  part.start.head<2>() = from;
  part.end.head<2>() = to;
  return part;
}

/// The pose of `piece` (of length `length`) `distance` along it.
Pose pose_at(const Segment& piece, double length, double distance) {
  return pose_along(piece, std::clamp(distance / length, 0.0, 1.0));
}

/// Bound on the largest distance of `arc` from `a` and `b` (each point's distance to the
/// nearer): sampled, plus half the spacing (a distance is 1-Lipschitz along the arc length).
double deviation(const Segment& arc, const Segment& a, const Segment& b, double tolerance) {
  const double length = path_length(arc);
  const int n = std::clamp(static_cast<int>(std::ceil(length / (kSampleSpacing * tolerance))), 16,
                           kMaxSamples);
  double worst = 0.0;
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector2d q = pose_along(arc, static_cast<double>(i) / n).head<2>();
    worst = std::max(worst, std::min(distance_to_piece(a, q), distance_to_piece(b, q)));
  }
  return worst + 0.5 * length / n;
}

/// The tangent arc of radius ρ at the corner of `before` and `after`, if it touches both
/// within the halves next to the corner and stays within the tolerance.
std::optional<CornerBlend> fillet(const Segment& before, double before_length, const Segment& after,
                                  double after_length, int side, double rho, double tolerance) {
  const auto oa = offset_of(before, true, side, rho), ob = offset_of(after, false, side, rho);
  if (!oa || !ob) return std::nullopt;
  const Eigen::Vector2d corner = before.end.head<2>();
  const auto centre = meet(*oa, *ob, corner);
  if (!centre) return std::nullopt;
  const Eigen::Vector2d ta = foot(before, true, *centre), tb = foot(after, false, *centre);
  const Segment cut_a = part_between(before, ta, corner);
  const Segment cut_b = part_between(after, corner, tb);
  CornerBlend blend;
  blend.cut_before = path_length(cut_a);
  blend.cut_after = path_length(cut_b);
  blend.radius = rho;
  if (!(blend.cut_before <= 0.5 * before_length && blend.cut_after <= 0.5 * after_length))
    return std::nullopt;  // beyond the halves, or a foot behind the corner (a sweep near 2π)
  blend.arc = before;
  blend.arc.kind = SegmentKind::arc;
  blend.arc.start = pose_at(before, before_length, before_length - blend.cut_before);
  blend.arc.end = pose_at(after, after_length, blend.cut_after);
  blend.arc.start.head<2>() = ta;
  blend.arc.end.head<2>() = tb;
  blend.arc.center = *centre;
  blend.arc.direction = static_cast<std::int8_t>(side);
  // Tangent in the direction of travel where it leaves `before` and joins `after`, not the
  // long way round.
  if (travel_direction(blend.arc, false).dot(travel_direction(cut_a, false)) <= 0.0 ||
      travel_direction(blend.arc, true).dot(travel_direction(cut_b, true)) <= 0.0 ||
      std::abs(arc_sweep(blend.arc)) > kPi)
    return std::nullopt;
  if (deviation(blend.arc, cut_a, cut_b, tolerance) > tolerance) return std::nullopt;
  return blend;
}

}  // namespace

Eigen::Vector2d travel_direction(const Segment& piece, bool at_end) {
  if (piece.kind == SegmentKind::line)
    return (piece.end.head<2>() - piece.start.head<2>()).normalized();
  const Eigen::Vector2d radial =
      ((at_end ? piece.end : piece.start).head<2>() - piece.center).normalized();
  return piece.direction * perpendicular(radial);
}

double distance_to_piece(const Segment& piece, const Eigen::Vector2d& point) {
  const Eigen::Vector2d a = piece.start.head<2>(), b = piece.end.head<2>();
  const double to_end = std::min((point - a).norm(), (point - b).norm());
  if (piece.kind == SegmentKind::line) {
    const Eigen::Vector2d d = b - a;
    if (!(d.squaredNorm() > 0.0)) return to_end;
    const double u = std::clamp((point - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    return (point - (a + u * d)).norm();
  }
  // Within the arc's sweep (the angle from its start in its direction): the radial distance.
  const Eigen::Vector2d r0 = a - piece.center, rq = point - piece.center;
  double angle = piece.direction * std::atan2(cross(r0, rq), r0.dot(rq));
  if (angle < 0.0) angle += 2.0 * kPi;
  if (angle > std::abs(arc_sweep(piece))) return to_end;
  return std::abs(rq.norm() - r0.norm());
}

std::optional<CornerBlend> blend_corner(const Segment& before, double before_length,
                                        const Segment& after, double after_length, double turn,
                                        double tolerance) {
  const double phi = std::abs(turn);
  if (!(tolerance > 0.0) || phi > kMaxBlendTurn) return std::nullopt;
  const int side = turn > 0.0 ? 1 : -1;
  const double half_tan = std::tan(phi / 2.0);
  const double line_radius = tolerance / (1.0 / std::cos(phi / 2.0) - 1.0);
  if (before.kind == SegmentKind::line && after.kind == SegmentKind::line) {
    const double cut = std::min({line_radius * half_tan, 0.5 * before_length, 0.5 * after_length});
    CornerBlend blend;
    blend.radius = cut / half_tan;
    blend.cut_before = blend.cut_after = cut;
    blend.arc = before;
    blend.arc.kind = SegmentKind::arc;
    blend.arc.start = pose_at(before, before_length, before_length - cut);
    blend.arc.end = pose_at(after, after_length, cut);
    blend.arc.direction = static_cast<std::int8_t>(side);
    blend.arc.center = blend.arc.start.head<2>() +
                       side * blend.radius * perpendicular(travel_direction(before, true));
    return blend;
  }
  // The largest feasible ρ: bracketed from the two lines' radius by doubling (or halving),
  // then bisected.
  auto at = [&](double rho) {
    return fillet(before, before_length, after, after_length, side, rho, tolerance);
  };
  std::optional<CornerBlend> best = at(line_radius);
  double feasible = line_radius, infeasible = line_radius;
  if (best) {
    for (int i = 0; i < kBracketSteps; ++i) {
      infeasible = 2.0 * feasible;
      std::optional<CornerBlend> wider = at(infeasible);
      if (!wider) break;
      feasible = infeasible;
      best = wider;
    }
  } else {
    for (int i = 0; i < kBracketSteps && !best; ++i) {
      infeasible = feasible;
      feasible /= 2.0;
      best = at(feasible);
    }
    if (!best) return std::nullopt;
  }
  while (infeasible - feasible > kRadiusPrecision * feasible) {
    const double mid = 0.5 * (feasible + infeasible);
    if (auto b = at(mid)) {
      feasible = mid;
      best = b;
    } else {
      infeasible = mid;
    }
  }
  return best;
}

}  // namespace archi
