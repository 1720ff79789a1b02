#pragma once
// Dense CAM-like contours for the continuous-path tests: chords of a circle or of a square,
// the program that cuts them, and the brute-force distance from a point to the polyline.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "archi/model/pose.hpp"

namespace archi::test {

/// A closed contour of chords about (1150, −550) mm: a circle of `radius_mm`, or with
/// `square` a square of that half side whose corners are sharp.
inline std::vector<Eigen::Vector2d> contour(double radius_mm, double chord_mm, bool square) {
  std::vector<Eigen::Vector2d> points;
  const Eigen::Vector2d centre(1.150, -0.550);
  const double r = radius_mm / 1000.0;
  if (square) {
    const Eigen::Vector2d corners[] = {{r, -r}, {r, r}, {-r, r}, {-r, -r}, {r, -r}};
    for (int c = 0; c < 4; ++c) {
      const int n = static_cast<int>(std::ceil(2.0 * radius_mm / chord_mm));
      for (int k = 0; k < n; ++k)
        points.push_back(centre + corners[c] + (corners[c + 1] - corners[c]) * k / n);
    }
  } else {
    const int n = static_cast<int>(std::ceil(2.0 * kPi * radius_mm / chord_mm));
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * kPi * k / n - kPi / 2.0;
      points.push_back(centre + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
  }
  points.push_back(points.front());
  return points;
}

/// The contour as a program: a rapid to its first point, then one G1 per chord at `feed`.
inline std::string program_of(const std::vector<Eigen::Vector2d>& points, double feed_mm_per_min,
                              const std::string& mode) {
  std::ostringstream p;
  p.precision(10);
  p << "G17 G21 G90 " << mode << "\nG0 X" << points[0].x() * 1e3 << " Y" << points[0].y() * 1e3
    << " C0\nG1 F" << feed_mm_per_min << "\n";
  for (std::size_t k = 1; k < points.size(); ++k)
    p << "X" << points[k].x() * 1e3 << " Y" << points[k].y() * 1e3 << "\n";
  p << "M2\n";
  return p.str();
}

inline double distance_to_polyline(const Eigen::Vector2d& q,
                                   const std::vector<Eigen::Vector2d>& line) {
  double best = 1e9;
  for (std::size_t k = 0; k + 1 < line.size(); ++k) {
    const Eigen::Vector2d d = line[k + 1] - line[k];
    const double u = std::clamp((q - line[k]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (q - (line[k] + u * d)).norm());
  }
  return best;
}

}  // namespace archi::test
