#pragma once
// Test helper: where a segment is at path parameter s ∈ [0, 1], computed from the segment's
// fields alone (not with the planner's code): lines straight, arcs about `center` with the
// radius blended from start to end, θ blended linearly. The time law does not change the
// path, so sampling s uniformly visits every point the core will command.
#include <cmath>
#include <vector>

#include "archi/model/pose.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi::test {

/// Swept angle of an arc (rad, > 0) from the angle between its radius vectors.
inline double arc_sweep(const Segment& s) {
  const Eigen::Vector2d a = s.start.head<2>() - s.center;
  const Eigen::Vector2d e = s.end.head<2>() - s.center;
  if (s.start.head<2>() == s.end.head<2>()) return 2.0 * kPi;
  const double between = std::atan2(a.x() * e.y() - a.y() * e.x(), a.dot(e));  // (−π, π]
  if (s.direction > 0) return between > 0.0 ? between : between + 2.0 * kPi;
  return between < 0.0 ? -between : 2.0 * kPi - between;
}

inline Pose point_at(const Segment& s, double u) {
  Pose p;
  p.z() = s.start.z() + u * (s.end.z() - s.start.z());
  if (s.kind == SegmentKind::line) {
    p.head<2>() = s.start.head<2>() + u * (s.end.head<2>() - s.start.head<2>());
    return p;
  }
  const Eigen::Vector2d a = s.start.head<2>() - s.center;
  const double r0 = a.norm();
  const double r1 = (s.end.head<2>() - s.center).norm();
  const double phi = std::atan2(a.y(), a.x()) + s.direction * u * arc_sweep(s);
  const double r = r0 + u * (r1 - r0);
  p.head<2>() = s.center + r * Eigen::Vector2d(std::cos(phi), std::sin(phi));
  return p;
}

/// n + 1 poses from start to end.
inline std::vector<Pose> sample(const Segment& s, int n) {
  std::vector<Pose> poses;
  for (int i = 0; i <= n; ++i) poses.push_back(point_at(s, static_cast<double>(i) / n));
  return poses;
}

/// Length in XY of the polyline through n + 1 samples: tends to the path length.
inline double sampled_length(const Segment& s, int n) {
  const std::vector<Pose> p = sample(s, n);
  double length = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) length += (p[i] - p[i - 1]).head<2>().norm();
  return length;
}

}  // namespace archi::test
