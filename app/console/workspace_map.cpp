#include "workspace_map.hpp"

#include <cmath>

#include "archi/model/workspace.hpp"

namespace archi::console {

WorkspaceMap::WorkspaceMap(const Machine& machine, const QRectF& region, double cell_m)
    : machine_(machine),
      region_(region),
      cell_(cell_m),
      columns_(static_cast<int>(std::ceil(region.width() / cell_m))),
      rows_(static_cast<int>(std::ceil(region.height() / cell_m))) {}

bool WorkspaceMap::update(double theta_rad, double tolerance_rad) {
  if (valid() && std::abs(theta_rad - theta_) <= tolerance_rad) return false;
  for (const Kept& k : kept_) {
    if (std::abs(theta_rad - k.theta) > tolerance_rad) continue;
    theta_ = k.theta;
    allowed_ = k.allowed;
    image_ = k.image;
    return true;
  }
  ++computed_;
  theta_ = theta_rad;
  allowed_.assign(static_cast<std::size_t>(columns_ * rows_), false);
  auto at = [this](int c, int r) { return static_cast<std::size_t>(r * columns_ + c); };
  for (int r = 0; r < rows_; ++r) {
    const double y = region_.bottom() - (r + 0.5) * cell_;  // row 0 at the largest y
    for (int c = 0; c < columns_; ++c) {
      const double x = region_.left() + (c + 0.5) * cell_;
      allowed_[at(c, r)] = check_workspace(machine_, Pose(x, y, theta_rad)).ok();
    }
  }
  image_ = QImage(columns_, rows_, QImage::Format_ARGB32_Premultiplied);
  image_.fill(Qt::transparent);
  const QRgb inside = qPremultiply(qRgba(60, 170, 80, 55));
  const QRgb edge = qPremultiply(qRgba(30, 120, 50, 200));
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < columns_; ++c) {
      if (!allowed_[at(c, r)]) continue;
      const bool border = c == 0 || r == 0 || c == columns_ - 1 || r == rows_ - 1 ||
                          !allowed_[at(c - 1, r)] || !allowed_[at(c + 1, r)] ||
                          !allowed_[at(c, r - 1)] || !allowed_[at(c, r + 1)];
      image_.setPixel(c, r, border ? edge : inside);
    }
  }
  kept_.push_front({theta_, allowed_, image_});
  if (kept_.size() > kKept) kept_.pop_back();
  return true;
}

bool WorkspaceMap::allowed(double x_m, double y_m) const {
  if (!valid()) return false;
  const int c = static_cast<int>(std::floor((x_m - region_.left()) / cell_));
  const int r = static_cast<int>(std::floor((region_.bottom() - y_m) / cell_));
  if (c < 0 || r < 0 || c >= columns_ || r >= rows_) return false;
  return allowed_[static_cast<std::size_t>(r * columns_ + c)];
}

}  // namespace archi::console
