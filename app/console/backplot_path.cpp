#include "backplot_path.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "archi/trajectory/path.hpp"

namespace archi::console {
namespace {

/// Where an arc's x, y path is half way round, and how far that lies from its chord.
struct ArcMiddle {
  Eigen::Vector2d point;
  double sagitta = 0.0;
};

ArcMiddle arc_middle(const Segment& s) {
  const Eigen::Vector2d a = s.start.head<2>() - s.center;
  const double r = a.norm();
  const double sweep = arc_sweep(s);
  const double middle = std::atan2(a.y(), a.x()) + sweep / 2.0;
  return {s.center + r * Eigen::Vector2d(std::cos(middle), std::sin(middle)),
          r * (1.0 - std::cos(sweep / 2.0))};
}

/// The distance from `p` to the line from `a` to `b`.
double distance_to_line(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

void BackplotPath::add(const Segment& segment, bool rapid) {
  if (join(segment, rapid)) return;
  pieces_.push_back(segment);
  rapid_.push_back(rapid);
  inner_.clear();
  if (pieces_.size() > most_ && tolerance_ < kMostTolerance_m) simplify();
}

bool BackplotPath::join(const Segment& segment, bool rapid) {
  if (tolerance_ <= 0.0 || pieces_.empty() || rapid_.back() != rapid ||
      inner_.size() + 3 > kMostInner)
    return false;
  Segment& last = pieces_.back();
  // The points the joined line must pass near: arcs' middles, the joint, those joined before.
  std::array<Eigen::Vector2d, 3> added;
  std::size_t n = 0;
  for (const Segment* s : {static_cast<const Segment*>(&last), &segment}) {
    if (s->kind != SegmentKind::arc) continue;
    const ArcMiddle m = arc_middle(*s);
    if (m.sagitta > tolerance_) return false;
    added.at(n++) = m.point;
  }
  added.at(n++) = last.end.head<2>();
  const Eigen::Vector2d a = last.start.head<2>(), b = segment.end.head<2>();
  const auto near = [&](const Eigen::Vector2d& p) {
    return distance_to_line(p, a, b) <= tolerance_;
  };
  if (!std::all_of(added.begin(), added.begin() + static_cast<std::ptrdiff_t>(n), near) ||
      !std::all_of(inner_.begin(), inner_.end(), near))
    return false;
  inner_.insert(inner_.end(), added.begin(), added.begin() + static_cast<std::ptrdiff_t>(n));
  last.kind = SegmentKind::line;
  last.end = segment.end;
  last.duration += segment.duration;
  return true;
}

void BackplotPath::simplify() {
  while (pieces_.size() > most_ / 4 * 3 && tolerance_ < kMostTolerance_m) {
    tolerance_ = tolerance_ > 0.0 ? 2.0 * tolerance_ : 1e-6;
    std::vector<Segment> pieces = std::move(pieces_);
    std::vector<bool> rapid = std::move(rapid_);
    pieces_.clear();
    rapid_.clear();
    inner_.clear();
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      if (join(pieces[k], rapid[k])) continue;
      pieces_.push_back(pieces[k]);
      rapid_.push_back(rapid[k]);
      inner_.clear();
    }
  }
}

}  // namespace archi::console
