#include "feed_along_path.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

#include "archi/trajectory/path.hpp"
#include "archi/trajectory/profile.hpp"
#include "archi/trajectory/sample.hpp"
#include "column_extremes.hpp"

namespace archi::console {
namespace {

/// Points in path order reduced over equal columns of the path length to the first, smallest,
/// largest and last of each column, the path's length not known beforehand: the columns start
/// a micrometre wide and double in width (two merged into one) whenever the points reach past
/// `columns` of them, so that at the end there are between columns / 2 and columns.
class GrowingColumns {
 public:
  explicit GrowingColumns(int columns) : columns_(static_cast<std::size_t>(std::max(2, columns))) {}

  void add(double x, double feed) {
    auto column = static_cast<std::size_t>(std::max(0.0, x / width_));
    while (column >= columns_) {
      for (std::size_t k = 0; k < columns_ / 2; ++k) {
        ColumnExtremes merged = kept_[2 * k];
        merged.merge(kept_[2 * k + 1]);
        kept_[k] = merged;
      }
      std::fill(kept_.begin() + static_cast<std::ptrdiff_t>(columns_ / 2), kept_.end(),
                ColumnExtremes{});
      width_ *= 2.0;
      column = static_cast<std::size_t>(std::max(0.0, x / width_));
    }
    kept_[column].add(next_++, x, feed);
  }

  /// mm: a column's width now.
  double width() const { return width_; }

  /// The kept points, in path order.
  void write(FeedCurve& out) {
    for (ColumnExtremes& column : kept_)
      column.flush([&](double x, double feed) {
        out.path_mm.push_back(x);
        out.feed_mm_min.push_back(feed);
      });
  }

 private:
  std::size_t columns_;
  double width_ = 1e-3;
  std::vector<ColumnExtremes> kept_ = std::vector<ColumnExtremes>(columns_);
  std::size_t next_ = 0;
};

}  // namespace

/// The two curves reduced as the segments come.
struct FeedAlongPathReducer::Columns {
  explicit Columns(int columns) : programmed(columns), planned(columns) {}
  GrowingColumns programmed, planned;
};

FeedAlongPathReducer::FeedAlongPathReducer(int columns)
    : columns_(std::make_unique<Columns>(columns)) {}

FeedAlongPathReducer::~FeedAlongPathReducer() = default;

void FeedAlongPathReducer::add(const Segment& s, std::optional<double> programmed) {
  const double length = 1000.0 * path_length(s);
  if (!(length > 0.0)) return;
  // Programmed: a step per change of F, its two corners.
  const double f = programmed.value_or(step_feed_);
  if (programmed && f != step_feed_) {
    if (step_feed_ >= 0.0) columns_->programmed.add(length_mm_, step_feed_);
    columns_->programmed.add(length_mm_, f);
    step_feed_ = f;
  }
  // Planned: instants in multiples of six per segment (the thirds of the sine ramp among
  // them), about three per column it spans.
  const double column_mm = columns_->planned.width();
  const int sixths = std::clamp(static_cast<int>(std::ceil(length / column_mm / 2.0)), 1, 16);
  const int n = 6 * sixths;
  for (int j = 0; j <= n; ++j) {
    const double tau = static_cast<double>(j) / n;
    const double along = evaluate(s.profile, tau, s.law).s;
    const Setpoint p = sample(s, tau * s.duration);
    columns_->planned.add(length_mm_ + along * length, 60000.0 * p.velocity.head<2>().norm());
  }
  length_mm_ += length;
}

FeedAlongPath FeedAlongPathReducer::result() && {
  FeedAlongPath out;
  if (step_feed_ >= 0.0) columns_->programmed.add(length_mm_, step_feed_);
  columns_->programmed.write(out.programmed);
  columns_->planned.write(out.planned);
  out.length_mm = length_mm_;
  return out;
}

double programmed_feed(const Block* block, const ProgramPlanning& planning) {
  if (block == nullptr || !block->motion) return 0.0;
  if (*block->motion == Motion::rapid) return planning.rapid_speed * 60000.0;
  return block->feed_mm_per_min ? *block->feed_mm_per_min * planning.feed_override : 0.0;
}

FeedAlongPath feed_along_path(const Program& program, std::span<const Segment> segments,
                              const ProgramPlanning& planning, int columns) {
  FeedAlongPathReducer feed(columns);
  for (const Segment& s : segments)
    feed.add(s, programmed_feed(program.block_at(s.source_line), planning));
  return std::move(feed).result();
}

FeedAlongPath feed_along_move(std::span<const Segment> segments, int columns) {
  FeedAlongPathReducer feed(columns);
  for (const Segment& s : segments) feed.add(s, std::nullopt);
  return std::move(feed).result();
}

}  // namespace archi::console
