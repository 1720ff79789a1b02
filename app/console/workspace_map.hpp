#pragma once
// Where the nacelle's centre may be at one angle θ: check_workspace sampled on a grid of
// (x, y), kept as an image for the mechanism view and recomputed only when θ has moved to an
// angle not among the last few mapped (a machine going back and forth maps each end once).
#include <QImage>
#include <QRectF>
#include <cstdint>
#include <deque>
#include <vector>

#include "archi/model/machine.hpp"

namespace archi::console {

class WorkspaceMap {
 public:
  /// `region`: x from left() to right(), y from top() to bottom() (m, top() < bottom());
  /// `cell_m`: grid step.
  WorkspaceMap(const Machine& machine, const QRectF& region, double cell_m);

  /// Maps θ if it differs from the mapped one by more than `tolerance_rad`: the map kept of
  /// an angle within the tolerance, else a new one. True if the map changed.
  bool update(double theta_rad, double tolerance_rad);
  /// Maps computed so far (a workspace check per cell each), not counting those reused.
  std::uint64_t computed() const { return computed_; }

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
  struct Kept {
    double theta;
    std::vector<bool> allowed;
    QImage image;
  };
  static constexpr std::size_t kKept = 6;
  std::deque<Kept> kept_;  ///< the newest first
  std::uint64_t computed_ = 0;
};

}  // namespace archi::console
