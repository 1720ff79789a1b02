#pragma once
// One pixel column of the M4 reduction (Jugel et al., VLDB 2014): of the points that fall in
// the column, the first, the smallest, the largest and the last, given back in their drawing
// order, so that a line through them covers exactly the pixels a line through all of them
// would. min_max_decimation.hpp reduces telemetry over time with it, feed_along_path.hpp the
// planned feed over the path length.
#include <algorithm>
#include <array>
#include <cstddef>

namespace archi::console {

class ColumnExtremes {
 public:
  /// Adds the point (x, y) to the column (opening it if it is closed); `order` ranks the
  /// points in drawing order.
  void add(std::size_t order, double x, double y) {
    const Point p{order, x, y};
    if (!open_) {
      first_ = low_ = high_ = p;
      open_ = true;
    }
    if (p.y < low_.y) low_ = p;
    if (p.y > high_.y) high_ = p;
    last_ = p;
  }

  bool open() const { return open_; }

  /// Adds the kept points of `later`, a column whose points all come after this one's.
  void merge(const ColumnExtremes& later) {
    if (!later.open_) return;
    for (const Point& p : {later.first_, later.low_, later.high_, later.last_})
      add(p.order, p.x, p.y);
    last_ = later.last_;
  }

  /// Gives the column's kept points to `emit(x, y)`, in their order and each once, and closes
  /// the column. Nothing if it is closed.
  template <class Emit>
  void flush(Emit&& emit) {
    if (!open_) return;
    std::array<Point, 4> kept{first_, low_, high_, last_};
    std::sort(kept.begin(), kept.end(),
              [](const Point& a, const Point& b) { return a.order < b.order; });
    for (std::size_t i = 0; i < kept.size(); ++i)
      if (i == 0 || kept[i].order != kept[i - 1].order) emit(kept[i].x, kept[i].y);
    open_ = false;
  }

 private:
  struct Point {
    std::size_t order = 0;
    double x = 0.0, y = 0.0;
  };
  Point first_, low_, high_, last_;
  bool open_ = false;
};

}  // namespace archi::console
