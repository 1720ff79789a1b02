#include "feed_along_path.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "archi/trajectory/path.hpp"
#include "archi/trajectory/profile.hpp"
#include "archi/trajectory/sample.hpp"
#include "column_extremes.hpp"

namespace archi::console {
namespace {

/// Points in path order reduced over equal columns of the path length to the first,
/// smallest, largest and last of each column, appended to a curve.
class ColumnReducer {
 public:
  ColumnReducer(double length_mm, int columns, FeedCurve& out)
      : width_(length_mm > 0.0 ? length_mm / std::max(1, columns) : 1.0),
        columns_(std::max(1, columns)),
        out_(out) {}

  void add(double x, double feed) {
    const int column = std::clamp(static_cast<int>(x / width_), 0, columns_ - 1);
    if (column != column_) flush();
    column_ = column;
    extremes_.add(next_++, x, feed);
  }

  void flush() {
    extremes_.flush([this](double x, double feed) {
      out_.path_mm.push_back(x);
      out_.feed_mm_min.push_back(feed);
    });
  }

 private:
  double width_;
  int columns_;
  FeedCurve& out_;
  int column_ = -1;
  std::size_t next_ = 0;
  ColumnExtremes extremes_;
};

/// mm/min that the segment's line asks: F × override, the rapid speed on G0; 0 for none.
double programmed_feed(const Segment& s, const Program& program, const ProgramPlanning& planning) {
  const Block* block = program.block_at(s.source_line);
  if (block == nullptr || !block->motion) return 0.0;
  if (*block->motion == Motion::rapid) return planning.rapid_speed * 60000.0;
  return block->feed_mm_per_min ? *block->feed_mm_per_min * planning.feed_override : 0.0;
}

/// Both curves along `segments`; `programmed_of` gives a segment's programmed feed (mm/min),
/// nothing where no feed is programmed (a move).
FeedAlongPath feed_along(
    std::span<const Segment> segments, int columns,
    const std::function<std::optional<double>(const Segment&)>& programmed_of) {
  FeedAlongPath out;
  std::vector<double> lengths_mm;
  lengths_mm.reserve(segments.size());
  for (const Segment& s : segments) {
    lengths_mm.push_back(1000.0 * path_length(s));
    out.length_mm += lengths_mm.back();
  }
  if (!(out.length_mm > 0.0)) return out;
  const double column_mm = out.length_mm / std::max(1, columns);

  ColumnReducer programmed(out.length_mm, columns, out.programmed);
  ColumnReducer planned(out.length_mm, columns, out.planned);
  double at_mm = 0.0;
  double step_feed = -1.0;  // the programmed step being drawn
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const Segment& s = segments[k];
    const double length = lengths_mm[k];
    if (!(length > 0.0)) continue;
    // Programmed: a step per change of F, its two corners.
    const std::optional<double> programmed_feed_here = programmed_of(s);
    const double f = programmed_feed_here.value_or(step_feed);
    if (programmed_feed_here && f != step_feed) {
      if (step_feed >= 0.0) programmed.add(at_mm, step_feed);
      programmed.add(at_mm, f);
      step_feed = f;
    }
    // Planned: instants in multiples of six per segment (the thirds of the sine ramp among
    // them), about three per column it spans.
    const int sixths = std::clamp(static_cast<int>(std::ceil(length / column_mm / 2.0)), 1, 16);
    const int n = 6 * sixths;
    for (int j = 0; j <= n; ++j) {
      const double tau = static_cast<double>(j) / n;
      const double along = evaluate(s.profile, tau, s.law).s;
      const Setpoint p = sample(s, tau * s.duration);
      planned.add(at_mm + along * length, 60000.0 * p.velocity.head<2>().norm());
    }
    at_mm += length;
  }
  if (step_feed >= 0.0) programmed.add(at_mm, step_feed);
  programmed.flush();
  planned.flush();
  return out;
}

}  // namespace

FeedAlongPath feed_along_path(const Program& program, std::span<const Segment> segments,
                              const ProgramPlanning& planning, int columns) {
  return feed_along(segments, columns, [&](const Segment& s) -> std::optional<double> {
    return programmed_feed(s, program, planning);
  });
}

FeedAlongPath feed_along_move(std::span<const Segment> segments, int columns) {
  return feed_along(segments, columns, [](const Segment&) { return std::optional<double>{}; });
}

}  // namespace archi::console
