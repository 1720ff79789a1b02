#include "archi/program/continuous_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "archi/program/corner_blend.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

constexpr double kMinLength = 1.0e-7;     ///< m: a piece shorter than this is dropped
constexpr double kSameTurnRate = 1.0e-6;  ///< rad/m: θ turns at the same rate on both sides
/// rad/s: the largest step of θ's rate a blend's end may make, a tenth of what the core's plan
/// check allows at a join (kJoinSpeedTolerance).
constexpr double kThetaRateStep = 1.0e-5;
constexpr double kMinArcSweep = 1.0e-6;     ///< rad: a shorter sub-arc is cut as its chord
constexpr double kTimeResolution = 1.0e-9;  ///< s: instants closer than this are one cut
/// s: a change of the feed's jerk this close to a cut is left inside the segment (the law's
/// polynomial misses it by less than (a / T_f) · (1e-4 s)³, under a nanometre).
constexpr double kCornerMerge = 1.0e-4;

/// The pose at distance `d` along a line or arc of length `length`.
Pose point_at(const Segment& s, double length, double d) {
  return pose_along(s, length > 0.0 ? std::clamp(d / length, 0.0, 1.0) : 0.0);
}

/// The part of `s` from distance d0 to d1 along it.
Segment part_of(const Segment& s, double length, double d0, double d1) {
  if (d0 <= 0.0 && d1 >= length) return s;
  Segment out = s;
  out.start = point_at(s, length, d0);
  out.end = point_at(s, length, d1);
  if (s.kind == SegmentKind::arc && std::abs(arc_sweep(s)) * (d1 - d0) / length < kMinArcSweep)
    out.kind = SegmentKind::line;
  return out;
}

/// One piece of the blended path: a (trimmed) programmed move or a corner's blend arc.
struct Piece {
  Segment geometry;
  double length = 0.0;      ///< m
  double limit = 0.0;       ///< m/s
  bool stop_after = false;  ///< the path comes to rest at its end
};

double turn_rate(const Segment& s, double length) { return (s.end.z() - s.start.z()) / length; }

/// m/s: the speed at which θ's rate steps by kThetaRateStep where dθ/dS changes by
/// `rate_step` (rad/m) at a join; infinite where it does not change.
double theta_speed(double rate_step) {
  return rate_step > 0.0 ? kThetaRateStep / rate_step : std::numeric_limits<double>::infinity();
}

/// Whether crossing `piece` at the θ speed for `rate_step` takes longer than stopping would:
/// braking from its limit and starting again lose limit / a, the smoothing T_f.
bool slower_than_a_stop(const Piece& piece, double rate_step, const PathSettings& settings) {
  return piece.length / theta_speed(rate_step) >
         piece.limit / settings.acceleration + settings.smoothing_time;
}

/// θ is linear in the path within each piece (segment.hpp), so where dθ/dS changes at a join
/// θ's rate steps there by v · Δ(dθ/dS). The shorter of the two pieces is held to the speed
/// that keeps the step within kThetaRateStep (the speed at a join is within both pieces'
/// limits, "The feed" in docs/continuous-path.md); where crossing it that slowly would take
/// longer than a stop, the path stops at the join instead.
void hold_theta_rate(std::vector<Piece>& pieces, const PathSettings& settings) {
  for (std::size_t k = 1; k < pieces.size(); ++k) {
    Piece& before = pieces[k - 1];
    Piece& after = pieces[k];
    if (before.stop_after) continue;
    const double step = std::abs(turn_rate(after.geometry, after.length) -
                                 turn_rate(before.geometry, before.length));
    if (!(step > 0.0)) continue;
    Piece& shorter = before.length < after.length ? before : after;
    if (slower_than_a_stop(shorter, step, settings)) {
      before.stop_after = true;
    } else {
      shorter.limit = std::min(shorter.limit, theta_speed(step));
    }
  }
}

/// The pieces of `moves`: lines trimmed where a corner is blended, blend arcs between them.
std::vector<Piece> pieces_of(std::span<const PathMove> moves, const PathSettings& settings) {
  const std::size_t n = moves.size();
  std::vector<double> length(n), trim_start(n, 0.0), trim_end(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) length[i] = path_length(moves[i].geometry);
  struct Join {
    bool stop = true;
    std::optional<Piece> blend;
  };
  std::vector<Join> joins(n);  // joins[i]: between move i and i + 1 (the last: the end)
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Segment& a = moves[i].geometry;
    const Segment& b = moves[i + 1].geometry;
    if (!(moves[i].blend_tolerance > 0.0)) continue;
    const Eigen::Vector2d out = travel_direction(a, true), in = travel_direction(b, false);
    const double turn = std::atan2(out.x() * in.y() - out.y() * in.x(), out.dot(in));
    const double rate_a = turn_rate(a, length[i]), rate_b = turn_rate(b, length[i + 1]);
    if (std::abs(turn) < kTangentAngle) {
      joins[i].stop = std::abs(rate_a - rate_b) > kSameTurnRate;
      continue;
    }
    const std::optional<CornerBlend> corner =
        blend_corner(a, length[i], b, length[i + 1], turn, moves[i].blend_tolerance);
    if (!corner) continue;
    Piece blend;
    blend.geometry = corner->arc;
    blend.geometry.source_line = b.source_line;
    blend.length = path_length(blend.geometry);  // radius · turn, as the sampler measures it
    blend.limit = std::min(
        {moves[i].feed, moves[i + 1].feed, std::sqrt(settings.acceleration * corner->radius)});
    // A blend that θ's rate would make crawl (hold_theta_rate) is not worth it: stop there.
    const double blend_rate = turn_rate(blend.geometry, blend.length);
    if (slower_than_a_stop(blend,
                           std::max(std::abs(blend_rate - rate_a), std::abs(rate_b - blend_rate)),
                           settings))
      continue;
    trim_end[i] = corner->cut_before;
    trim_start[i + 1] = corner->cut_after;
    joins[i].stop = false;
    joins[i].blend = blend;
  }
  std::vector<Piece> pieces;
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& g = moves[i].geometry;
    Piece p;
    p.geometry = part_of(g, length[i], trim_start[i], length[i] - trim_end[i]);
    // Ending exactly where the blends start and end: on an arc whose radius changes along it
    // (rounded I J) they are on its circle at the corner, not where the fraction lands.
    if (i > 0 && joins[i - 1].blend) p.geometry.start = joins[i - 1].blend->geometry.end;
    if (joins[i].blend) p.geometry.end = joins[i].blend->geometry.start;
    p.length = path_length(p.geometry);
    p.limit = moves[i].feed;
    if (g.kind == SegmentKind::arc) {
      const double r =
          std::min((g.start.head<2>() - g.center).norm(), (g.end.head<2>() - g.center).norm());
      p.limit = std::min(p.limit, std::sqrt(settings.acceleration * r));
    }
    p.stop_after = joins[i].stop;
    if (p.length > kMinLength) {
      pieces.push_back(p);
    } else if (!pieces.empty()) {
      pieces.back().stop_after = pieces.back().stop_after || p.stop_after;
    }
    if (joins[i].blend) pieces.push_back(*joins[i].blend);
  }
  if (!pieces.empty()) pieces.back().stop_after = true;
  hold_theta_rate(pieces, settings);
  return pieces;
}

/// A phase of the unsmoothed feed: constant acceleration from `start` for `duration`.
struct Phase {
  double start = 0.0, duration = 0.0;  ///< s
  double distance = 0.0, speed = 0.0;  ///< m, m/s at its start
  double acceleration = 0.0;           ///< m/s²
  double area = 0.0;                   ///< ∫ distance dt up to its start (m·s)
};

/// The unsmoothed feed at one instant: distance, its time integral, speed.
struct FeedState {
  double distance = 0.0, area = 0.0, speed = 0.0;
};

/// The feed `u` seconds into phase `p` (constant acceleration).
FeedState within(const Phase& p, double u) {
  return {p.distance + p.speed * u + p.acceleration * u * u / 2.0,
          p.area + p.distance * u + p.speed * u * u / 2.0 + p.acceleration * u * u * u / 6.0,
          p.speed + p.acceleration * u};
}

/// The feed of pieces that come to rest only at the end: fastest under |v̇| ≤ a and each
/// piece's limit, from rest to rest, as phases of constant acceleration.
std::vector<Phase> feed_of(std::span<const Piece> pieces, double a) {
  const std::size_t n = pieces.size();
  std::vector<double> join(n + 1, 0.0);  // speed at the start of piece k
  for (std::size_t k = 1; k < n; ++k) join[k] = std::min(pieces[k - 1].limit, pieces[k].limit);
  for (std::size_t k = n; k-- > 1;)
    join[k] = std::min(join[k], std::sqrt(join[k + 1] * join[k + 1] + 2.0 * a * pieces[k].length));
  for (std::size_t k = 1; k < n; ++k)
    join[k] =
        std::min(join[k], std::sqrt(join[k - 1] * join[k - 1] + 2.0 * a * pieces[k - 1].length));
  std::vector<Phase> phases;  // durations and accelerations; the rest is filled in below
  auto add = [&](double v0, double v1, double length, double acceleration) {
    if (length <= 0.0) return;
    const double duration = acceleration != 0.0 ? (v1 - v0) / acceleration : length / v0;
    if (!(duration > 0.0)) return;
    if (!phases.empty() && phases.back().acceleration == acceleration) {
      phases.back().duration += duration;
    } else {
      Phase p;
      p.duration = duration;
      p.acceleration = acceleration;
      phases.push_back(p);
    }
  };
  for (std::size_t k = 0; k < n; ++k) {
    const double u0 = join[k], u1 = join[k + 1], L = pieces[k].length;
    const double peak =
        std::min(pieces[k].limit, std::sqrt((2.0 * a * L + u0 * u0 + u1 * u1) / 2.0));
    const double up = std::max(0.0, (peak * peak - u0 * u0) / (2.0 * a));
    const double down = std::max(0.0, (peak * peak - u1 * u1) / (2.0 * a));
    add(u0, peak, up, a);
    add(peak, peak, L - up - down, 0.0);
    add(peak, u1, down, -a);
  }
  // Where each merged phase starts.
  FeedState state;
  double start = 0.0;
  for (Phase& p : phases) {
    p.start = start;
    p.distance = state.distance;
    p.area = state.area;
    p.speed = state.speed;
    state = within(p, p.duration);
    start += p.duration;
  }
  return phases;
}

/// The unsmoothed feed at any instant (at rest before and after), and its moving average.
class SmoothedFeed {
 public:
  SmoothedFeed(std::vector<Phase> phases, double smoothing)
      : phases_(std::move(phases)),
        window_(smoothing),
        end_(phases_.back().start + phases_.back().duration),
        last_(within(phases_.back(), phases_.back().duration)) {}

  double duration() const { return end_ + window_; }

  /// s(t), ṡ(t), s̈(t) of the averaged feed.
  void smoothed(double t, double& s, double& v, double& a) const {
    const FeedState now = at(t), before = at(t - window_);
    s = (now.area - before.area) / window_;
    v = (now.distance - before.distance) / window_;
    a = (now.speed - before.speed) / window_;
  }

  /// The instants where the averaged feed's acceleration changes slope.
  std::vector<double> corners() const {
    std::vector<double> out;
    for (const Phase& p : phases_) {
      out.push_back(p.start);
      out.push_back(p.start + window_);
    }
    out.push_back(end_);
    out.push_back(end_ + window_);
    return out;
  }

 private:
  /// The unsmoothed feed at t: at rest before the start and after the end.
  FeedState at(double t) const {
    if (t <= 0.0) return {};
    if (t >= end_) return {last_.distance, last_.area + last_.distance * (t - end_), 0.0};
    auto it = std::upper_bound(phases_.begin(), phases_.end(), t,
                               [](double x, const Phase& p) { return x < p.start; });
    const Phase& p = *(it - 1);
    return within(p, std::min(t - p.start, p.duration));
  }

  std::vector<Phase> phases_;
  double window_ = 0.0, end_ = 0.0;
  FeedState last_;  ///< at the end of the last phase
};

/// Lowers the limits where the moving average over `window` (s) could lift the speed above
/// one: piece j's limit v_j also holds within v_j · window of it. The smoothed position is the
/// average of the unsmoothed positions over the window; crossing v_j · window at v_j or less
/// takes the whole window, so while the smoothed position is on piece j every unsmoothed
/// speed it averages is at most v_j. First the pieces are cut where that reach ends inside
/// them, so that only the part within it is lowered.
std::vector<Piece> lower_limits(const std::vector<Piece>& pieces, double window) {
  const std::size_t n = pieces.size();
  std::vector<double> begin(n + 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) begin[k + 1] = begin[k] + pieces[k].length;
  double fastest = 0.0;
  for (const Piece& p : pieces) fastest = std::max(fastest, p.limit);
  const double farthest = fastest * window;
  // How far into each piece, from its start and from its end, a slower piece reaches.
  std::vector<Piece> cut;
  for (std::size_t k = 0; k < n; ++k) {
    double head = 0.0, tail = 0.0;
    for (std::size_t j = k; j-- > 0 && begin[k] - begin[j + 1] < farthest;)
      if (pieces[j].limit < pieces[k].limit)
        head = std::max(head, pieces[j].limit * window - (begin[k] - begin[j + 1]));
    for (std::size_t j = k + 1; j < n && begin[j] - begin[k + 1] < farthest; ++j)
      if (pieces[j].limit < pieces[k].limit)
        tail = std::max(tail, pieces[j].limit * window - (begin[j] - begin[k + 1]));
    const Piece& p = pieces[k];
    std::vector<double> at{0.0};
    if (head > kMinLength && head < p.length - kMinLength) at.push_back(head);
    if (tail > kMinLength && p.length - tail > at.back() + kMinLength)
      at.push_back(p.length - tail);
    at.push_back(p.length);
    for (std::size_t c = 0; c + 1 < at.size(); ++c) {
      Piece part = p;
      part.geometry = part_of(p.geometry, p.length, at[c], at[c + 1]);
      part.length = path_length(part.geometry);
      part.stop_after = c + 2 == at.size() && p.stop_after;
      cut.push_back(part);
    }
  }
  std::vector<double> from(cut.size() + 1, 0.0), limit(cut.size());
  for (std::size_t k = 0; k < cut.size(); ++k) {
    from[k + 1] = from[k] + cut[k].length;
    limit[k] = cut[k].limit;
  }
  for (std::size_t j = 0; j < cut.size(); ++j) {
    // Less the length the cuts above are exact to: a piece that starts where the reach
    // ends is not in it.
    const double reach = limit[j] * window - kMinLength;
    for (std::size_t k = j; k-- > 0 && from[k + 1] > from[j] - reach;)
      cut[k].limit = std::min(cut[k].limit, limit[j]);
    for (std::size_t k = j + 1; k < cut.size() && from[k] < from[j + 1] + reach; ++k)
      cut[k].limit = std::min(cut[k].limit, limit[j]);
  }
  return cut;
}

/// Cuts the smoothed motion along `pieces` into path-law segments.
std::vector<Segment> segments_of(std::span<const Piece> pieces, const SmoothedFeed& feed) {
  double total = 0.0;
  for (const Piece& p : pieces) total += p.length;
  // The instant the smoothed feed reaches each piece's end (s(t) rises monotonically).
  std::vector<double> cuts;
  double s_end = 0.0;
  for (std::size_t k = 0; k + 1 < pieces.size(); ++k) {
    s_end += pieces[k].length;
    double lo = 0.0, hi = feed.duration();
    for (int it = 0; it < 100 && hi - lo > 1e-12; ++it) {
      const double mid = 0.5 * (lo + hi);
      double s = 0, v = 0, a = 0;
      feed.smoothed(mid, s, v, a);
      (s < s_end ? lo : hi) = mid;
    }
    cuts.push_back(0.5 * (lo + hi));
  }
  const std::vector<double> piece_cuts = cuts;
  std::vector<double> corners = feed.corners();
  std::sort(corners.begin(), corners.end());
  double last_corner = -1.0;
  for (double c : corners) {
    if (c <= kCornerMerge || c >= feed.duration() - kCornerMerge || c - last_corner < kCornerMerge)
      continue;
    const auto near = std::lower_bound(piece_cuts.begin(), piece_cuts.end(), c - kCornerMerge);
    if (near != piece_cuts.end() && std::abs(*near - c) < kCornerMerge) continue;
    cuts.push_back(c);
    last_corner = c;
  }
  cuts.push_back(0.0);
  cuts.push_back(feed.duration());
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end(),
                         [](double x, double y) { return y - x < kTimeResolution; }),
             cuts.end());
  std::vector<double> starts(pieces.size(), 0.0);
  for (std::size_t k = 1; k < pieces.size(); ++k) starts[k] = starts[k - 1] + pieces[k - 1].length;

  std::vector<Segment> out;
  std::size_t piece = 0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double ta = cuts[i], tb = cuts[i + 1];
    double sa = 0, va = 0, aa = 0, sb = 0, vb = 0, ab = 0;
    feed.smoothed(ta, sa, va, aa);
    feed.smoothed(tb, sb, vb, ab);
    if (i == 0) sa = va = aa = 0.0;
    if (i + 2 == cuts.size()) {
      sb = total;
      vb = ab = 0.0;
    }
    while (piece + 1 < pieces.size() && (sa + sb) / 2.0 > starts[piece + 1]) ++piece;
    // Land exactly on a piece's ends where the cut is one.
    const double p0 = starts[piece], p1 = p0 + pieces[piece].length;
    if (std::abs(sa - p0) < 1e-12) sa = p0;
    if (std::abs(sb - p1) < 1e-12) sb = p1;
    const double length = sb - sa;
    if (!(length > 0.0)) continue;
    Segment seg = part_of(pieces[piece].geometry, pieces[piece].length, sa - p0, sb - p0);
    if (!out.empty()) seg.start = out.back().end;  // joined exactly
    seg.profile = Profile::path;
    seg.duration = tb - ta;
    // Normalised by the length the sampler will see, so that the speeds at the ends are the
    // feed's whatever the rounding of the part's end points.
    const double T = seg.duration, L = path_length(seg);
    seg.law = {va * T / L, aa * T * T / L, vb * T / L, ab * T * T / L};
    out.push_back(seg);
  }
  return out;
}

}  // namespace

std::vector<Segment> plan_continuous_path(std::span<const PathMove> moves,
                                          const PathSettings& settings) {
  std::vector<Segment> out;
  if (moves.empty()) return out;
  std::vector<Piece> all = pieces_of(moves, settings);
  double a = settings.acceleration;
  for (const Piece& p : all) {
    const double rate = std::abs(turn_rate(p.geometry, p.length));
    if (rate > 0.0) a = std::min(a, settings.angular_acceleration / rate);
  }
  // Each stretch between two stops on its own, from rest to rest.
  std::size_t first = 0;
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (!all[k].stop_after) continue;
    const std::vector<Piece> programmed(all.begin() + static_cast<std::ptrdiff_t>(first),
                                        all.begin() + static_cast<std::ptrdiff_t>(k + 1));
    first = k + 1;
    const std::vector<Piece> stretch = lower_limits(programmed, settings.smoothing_time);
    const SmoothedFeed feed(feed_of(stretch, a), settings.smoothing_time);
    for (const Segment& s : segments_of(stretch, feed)) out.push_back(s);
  }
  return out;
}

}  // namespace archi
