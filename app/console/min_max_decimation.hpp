#pragma once
// Decimation of a channel for drawing: per pixel column, the first, smallest, largest and
// last sample (in time order), so that a line through the result covers exactly the pixels
// a line through every sample would (the "M4" reduction of Jugel et al., VLDB 2014). A
// minute of 2 kHz data becomes at most four points per column.
#include <vector>

#include "sample_ring.hpp"

namespace archi::console {

struct DecimatedCurve {
  std::vector<double> t;  ///< s
  std::vector<double> v;
  double min = 0.0;  ///< smallest value inside [t0, t1], for autoscaling
  double max = 0.0;
  bool empty() const { return t.empty(); }
};

/// Samples of `channel` with time in [t0, t1] (and their neighbours just outside, so the
/// line reaches the edges) reduced to ≤ 4 per column over `columns` equal columns.
/// Reuses `out`'s storage.
void decimate_min_max(const SampleRing& ring, Channel channel, double t0, double t1, int columns,
                      DecimatedCurve& out);

/// Extends `out` (decimated over the same t0, t1, columns) with the samples from its last
/// point's time to the ring's newest: a live plot decimates only what came since its last
/// frame. The last point is decimated again with the new ones, so the line stays joined; a
/// column split between two calls keeps the extremes of both parts. An empty `out` starts
/// from t0 (with the neighbour before it).
void append_min_max(const SampleRing& ring, Channel channel, double t0, double t1, int columns,
                    DecimatedCurve& out);

}  // namespace archi::console
