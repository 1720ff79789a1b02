#include "archi/program/feed_caps.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "archi/model/pose.hpp"
#include "archi/trajectory/path.hpp"

namespace archi {
namespace {

constexpr double kMetresPerMinute = 60000.0;  ///< mm/min in m/s

// How far along a run the distance measure of each piece reaches: its start and end.
struct Span {
  double begin = 0.0, end = 0.0;
};

// The highest of two caps, an unbounded one left out.
double faster(double highest, double cap) {
  return std::isfinite(cap) ? std::max(highest, cap) : highest;
}

// The lowest of `cap(j)` over the pieces j within τ · (the highest cap from j to k) of piece k,
// behind and ahead. Past the first piece out of reach none is in reach: the highest cap only
// grows with the distance.
template <typename Cap>
double lowest_near(const std::vector<Span>& spans, std::size_t k, double tau, Cap cap) {
  double lowest = cap(k);
  double highest = faster(0.0, cap(k));
  for (std::size_t j = k; j-- > 0;) {
    highest = faster(highest, cap(j));
    if (spans[j].end < spans[k].begin - tau * highest) break;
    lowest = std::min(lowest, cap(j));
  }
  highest = faster(0.0, cap(k));
  for (std::size_t j = k + 1; j < spans.size(); ++j) {
    highest = faster(highest, cap(j));
    if (spans[j].begin > spans[k].end + tau * highest) break;
    lowest = std::min(lowest, cap(j));
  }
  return lowest;
}

}  // namespace

bool moves_along(const Segment& s) {
  return path_length(s) > 0.0 || std::abs(s.end.z() - s.start.z()) > 0.0;
}

bool ends_at_rest(const Segment& s) {
  return s.profile != Profile::path || !(std::abs(s.law.rate_out) > 1e-12);
}

FeedCap feed_cap_of(const Segment& s, const Block* block, const ProgramPlanning& planning) {
  FeedCap cap;
  if (block == nullptr || !block->motion) return cap;
  if (*block->motion == Motion::rapid) return {planning.rapid_speed, planning.rapid_turn_rate};
  if (!block->feed_mm_per_min) return cap;
  const double f = *block->feed_mm_per_min * planning.feed_override;
  if (path_length(s) > 0.0)
    cap.speed = f / kMetresPerMinute;
  else
    cap.turn_rate = radians(f) / 60.0;  // a move that only turns: F in degrees a minute
  return cap;
}

void lower_caps_near_lower_ones(const std::vector<Segment>& run, std::vector<FeedCap>& caps,
                                double smoothing_time) {
  std::vector<Span> along(run.size()), turning(run.size());
  double at = 0.0, angle = 0.0;
  for (std::size_t k = 0; k < run.size(); ++k) {
    along[k] = {at, at += path_length(run[k])};
    turning[k] = {angle, angle += std::abs(run[k].end.z() - run[k].start.z())};
  }
  const std::vector<FeedCap> given = caps;
  for (std::size_t k = 0; k < run.size(); ++k) {
    caps[k].speed =
        lowest_near(along, k, smoothing_time, [&](std::size_t j) { return given[j].speed; });
    caps[k].turn_rate =
        lowest_near(turning, k, smoothing_time, [&](std::size_t j) { return given[j].turn_rate; });
  }
}

}  // namespace archi
