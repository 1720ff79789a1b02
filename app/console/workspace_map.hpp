#pragma once
// Where the nacelle's centre may be at one angle θ: check_workspace sampled on a grid of
// (x, y), kept as an image for the mechanism view and recomputed only when θ has moved.
#include <QImage>
#include <QRectF>
#include <vector>

#include "archi/model/machine.hpp"

namespace archi::console {

class WorkspaceMap {
 public:
  /// `region`: x from left() to right(), y from top() to bottom() (m, top() < bottom());
  /// `cell_m`: grid step.
  WorkspaceMap(const Machine& machine, const QRectF& region, double cell_m);

  /// Recomputes if θ differs from the mapped one by more than `tolerance_rad`. True if it did.
  bool update(double theta_rad, double tolerance_rad);

  /// One pixel per cell, row 0 at the largest y: allowed cells shaded, their edge darker,
  /// forbidden ones transparent.
  const QImage& image() const { return image_; }
  const QRectF& region() const { return region_; }
  double theta() const { return theta_; }
  bool valid() const { return !image_.isNull(); }
  /// Whether the cell holding (x, y) was allowed (false outside the region).
  bool allowed(double x_m, double y_m) const;

 private:
  Machine machine_;
  QRectF region_;
  double cell_;
  int columns_;
  int rows_;
  double theta_ = 0.0;
  std::vector<bool> allowed_;
  QImage image_;
};

}  // namespace archi::console
