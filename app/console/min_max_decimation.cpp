#include "min_max_decimation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "column_extremes.hpp"

namespace archi::console {
namespace {

/// Decimates ring samples [begin, end) onto the columns of [t0, t1], appending to `out`.
void decimate_into(const SampleRing& ring, Channel channel, double t0, double t1, int columns,
                   std::size_t begin, std::size_t end, DecimatedCurve& out) {
  const double* times = ring.time_data();
  const double* values = ring.value_data(channel);
  const std::size_t capacity = ring.capacity();
  const double per_column = static_cast<double>(columns) / (t1 - t0);
  const double column_width = (t1 - t0) / static_cast<double>(columns);

  // A point already in `out` (the last one, decimated again by append_min_max) is not repeated.
  auto emit = [&](double t, double v) {
    if (!out.t.empty() && out.t.back() == t) return;
    out.t.push_back(t);
    out.v.push_back(v);
  };
  ColumnExtremes column;
  double boundary = -std::numeric_limits<double>::infinity();  // end of the current column
  std::size_t k = ring.slot(begin);
  for (std::size_t i = begin; i < end; ++i, k = k + 1 == capacity ? 0 : k + 1) {
    const double t = times[k];
    const double v = values[k];
    if (t >= t0 && t <= t1) {
      out.min = std::min(out.min, v);
      out.max = std::max(out.max, v);
    }
    if (!column.open() || t >= boundary) {  // a new column (the division only once per column)
      column.flush(emit);
      boundary = t0 + (std::floor((t - t0) * per_column) + 1.0) * column_width;
    }
    column.add(i, t, v);
  }
  column.flush(emit);
}

}  // namespace

void decimate_min_max(const SampleRing& ring, Channel channel, double t0, double t1, int columns,
                      DecimatedCurve& out) {
  out.t.clear();
  out.v.clear();
  out.min = std::numeric_limits<double>::infinity();
  out.max = -std::numeric_limits<double>::infinity();
  if (ring.size() == 0 || !(t1 > t0) || columns < 1) return;

  std::size_t begin = ring.lower_bound(t0);
  std::size_t end = ring.lower_bound(t1);
  while (end < ring.size() && ring.time(end) <= t1) ++end;  // samples exactly at t1
  if (begin > 0) --begin;
  if (end < ring.size()) ++end;
  decimate_into(ring, channel, t0, t1, columns, begin, end, out);
  if (out.min > out.max) out.min = out.max = 0.0;  // only neighbours outside the window
}

void append_min_max(const SampleRing& ring, Channel channel, double t0, double t1, int columns,
                    DecimatedCurve& out) {
  if (out.empty()) {
    out.min = std::numeric_limits<double>::infinity();
    out.max = -std::numeric_limits<double>::infinity();
  }
  if (ring.size() == 0 || !(t1 > t0) || columns < 1) return;
  std::size_t begin = ring.lower_bound(out.empty() ? t0 : out.t.back());
  if (out.empty() && begin > 0) --begin;
  decimate_into(ring, channel, t0, t1, columns, begin, ring.size(), out);
}

}  // namespace archi::console
