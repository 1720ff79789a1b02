#include "path_margins.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"
#include "qt_text.hpp"

namespace archi::console {
namespace {

/// Collects the stretches point by point.
class Stretches {
 public:
  Stretches(const Machine& machine, const WorkspaceMargin& margin)
      : machine_(machine), margin_(margin) {}

  void add(const Pose& x, int line) {
    const auto slack = workspace_slack(machine_, x);
    // A pose the arms cannot reach is beyond every limit: the plan check refuses it.
    const NearLimit limit = slack ? near_limit(*slack, margin_) : NearLimit::none;
    if (limit == NearLimit::none) {
      if (open_) {
        out_.back().points.push_back(x);  // the point after: the stretch spans its crossing
        open_ = false;
      }
      return;
    }
    if (!open_) {
      out_.emplace_back();
      open_ = true;
    }
    NearStretch& s = out_.back();
    if (s.points.size() >= kMostStretchPoints) thin(s.points);
    s.points.push_back(x);
    const double used = 1.0 - used_fraction(*slack, limit);
    if (s.limit == NearLimit::none || used > s.used) {
      s.limit = limit;
      s.used = used;
      s.what = qt_text(describe_near(*slack, limit, machine_.limits));
      s.line = line;
    }
  }

  std::vector<NearStretch> take() { return std::move(out_); }

  /// Every other point of `points`, the first kept.
  static void thin(std::vector<Pose>& points) {
    std::size_t kept = 0;
    for (std::size_t k = 0; k < points.size(); k += 2) points[kept++] = points[k];
    points.resize(kept);
  }

 private:
  double used_fraction(const WorkspaceSlack& slack, NearLimit limit) const {
    switch (limit) {
      case NearLimit::stroke:
        return slack.stroke / margin_.stroke;
      case NearLimit::arms_flat:
      case NearLimit::arms_vertical:
        return slack.arm_angle / margin_.arm_angle;
      case NearLimit::drives_too_close:
        return slack.spacing / margin_.spacing;
      case NearLimit::none:
        break;
    }
    return 1.0;
  }

  const Machine& machine_;
  WorkspaceMargin margin_;
  std::vector<NearStretch> out_;
  bool open_ = false;
};

}  // namespace

std::vector<NearStretch> near_stretches(const Machine& machine, const WorkspaceMargin& margin,
                                        std::span<const Pose> path) {
  Stretches s(machine, margin);
  for (const Pose& x : path) s.add(x, 0);
  return s.take();
}

std::vector<NearStretch> near_stretches(const Machine& machine, const WorkspaceMargin& margin,
                                        std::span<const Segment> segments, double step_m,
                                        double step_rad) {
  Stretches s(machine, margin);
  for (const Segment& seg : segments) {
    const double turn = std::abs(seg.end.z() - seg.start.z());
    const int n = std::max(1, static_cast<int>(std::max(std::ceil(path_length(seg) / step_m),
                                                        std::ceil(turn / step_rad))));
    for (int i = 0; i <= n; ++i)
      s.add(pose_along(seg, static_cast<double>(i) / n), seg.source_line);
  }
  return s.take();
}

std::size_t keep_nearest(std::vector<NearStretch>& stretches, std::size_t most) {
  if (stretches.size() <= most) return 0;
  std::vector<std::size_t> order(stretches.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return stretches[a].used > stretches[b].used;
  });
  std::vector<bool> kept(stretches.size(), false);
  for (std::size_t k = 0; k < most; ++k) kept[order[k]] = true;
  std::size_t at = 0;
  for (std::size_t k = 0; k < stretches.size(); ++k) {
    if (!kept[k]) continue;
    if (at != k) stretches[at] = std::move(stretches[k]);
    ++at;
  }
  const std::size_t dropped = stretches.size() - at;
  stretches.resize(at);
  return dropped;
}

const NearStretch* nearest(const std::vector<NearStretch>& stretches) {
  const auto it =
      std::max_element(stretches.begin(), stretches.end(),
                       [](const NearStretch& a, const NearStretch& b) { return a.used < b.used; });
  return it == stretches.end() ? nullptr : &*it;
}

}  // namespace archi::console
