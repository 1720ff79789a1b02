#include "archi/program/continuous_path.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

#include "archi/program/corner_blend.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

constexpr double kMinLength = 1.0e-7;     ///< m: a piece shorter than this is dropped
constexpr double kSameTurnRate = 1.0e-6;  ///< rad/m: θ turns at the same rate on both sides
/// The largest share of the angular acceleration a blend's bending of θ (v² · d²θ/dS²) may
/// take; the rest is left to dθ/dS · v̇, the feed's acceleration.
constexpr double kBendShare = 0.5;
constexpr int kWindowBisections = 30;  ///< of a θ window's reach: to 10⁻⁹ of the room
/// m: the least reach of a tangent join's θ window into each move (where a shorter one would
/// do): well above kMinLength, so that its parts are cut from the moves.
constexpr double kLeastTangentReach = 1.0e-6;
constexpr double kMinArcSweep = 1.0e-6;     ///< rad: a shorter sub-arc is cut as its chord
constexpr double kTimeResolution = 1.0e-9;  ///< s: instants closer than this are one cut
/// s: a change of the feed's jerk this close to a cut is left inside the segment (the law's
/// polynomial misses it by less than (a / T_f) · (1e-4 s)³, under a nanometre).
constexpr double kCornerMerge = 1.0e-4;

/// The fraction of a line or arc of length `length` at distance `d` along it.
double fraction_at(double length, double d) {
  return length > 0.0 ? std::clamp(d / length, 0.0, 1.0) : 0.0;
}

/// The θ law of `s` (its ends as they are) whose slopes dθ/ds are `slope_in` and `slope_out`.
ThetaLaw with_slopes(const Segment& s, double slope_in, double slope_out) {
  const double delta = s.end.z() - s.start.z();
  return {slope_in - delta, slope_out - delta};
}

/// The part of `s` from distance d0 to d1 along it. θ on it is the same curve: in the part's
/// own parameter its slopes are the whole's times the part's share of it (a linear θ stays
/// linear as it is, without rounding).
Segment part_of(const Segment& s, double length, double d0, double d1) {
  if (d0 <= 0.0 && d1 >= length) return s;
  Segment out = s;
  const double f0 = fraction_at(length, d0), f1 = fraction_at(length, d1);
  const PathDerivatives from = derivatives_along(s, f0), to = derivatives_along(s, f1);
  out.start = from.pose;
  out.end = to.pose;
  if (s.theta.bend_in != 0.0 || s.theta.bend_out != 0.0)
    out.theta = with_slopes(out, (f1 - f0) * from.first.z(), (f1 - f0) * to.first.z());
  if (s.kind == SegmentKind::arc && std::abs(arc_sweep(s)) * (d1 - d0) / length < kMinArcSweep)
    out.kind = SegmentKind::line;
  return out;
}

/// One piece of the blended path: a (trimmed) programmed move or a corner's blend arc.
struct Piece {
  Segment geometry;
  double length = 0.0;        ///< m
  double limit = 0.0;         ///< m/s
  double acceleration = 0.0;  ///< m/s²: the largest |v̇| along it
  double bending = 0.0;       ///< rad/s²: the angular acceleration θ's bend takes at `limit`
  bool stop_after = false;    ///< the path comes to rest at its end
};

/// Piece `p` cut at the distances `at` along it (0, …, its length): the parts in order, the
/// last one stopping where `p` stops.
std::vector<Piece> cut_at(const Piece& p, const std::vector<double>& at) {
  std::vector<Piece> parts;
  for (std::size_t c = 0; c + 1 < at.size(); ++c) {
    Piece part = p;
    part.geometry = part_of(p.geometry, p.length, at[c], at[c + 1]);
    part.length = path_length(part.geometry);
    part.stop_after = c + 2 == at.size() && p.stop_after;
    parts.push_back(part);
  }
  return parts;
}

double turn_rate(const Segment& s, double length) { return (s.end.z() - s.start.z()) / length; }

/// θ across a blended corner: over a window of the path from a point on the first move to a
/// point on the second (the blend and, where θ's rate changes, parts of the trimmed moves next
/// to it), the cubic in S through the programmed θ at both ends of the window with the moves'
/// own dθ/dS there (ThetaLaw), so that θ's rate is continuous wherever the window starts and
/// ends, at any speed. Held as the θ law of a segment of the window's length whose x, y are
/// not used.
class ThetaWindow {
 public:
  ThetaWindow(double theta0, double rate0, double theta1, double rate1, double length)
      : length_(length) {
    curve_.start.z() = theta0;
    curve_.end.z() = theta1;
    curve_.theta = with_slopes(curve_, rate0 * length, rate1 * length);
  }

  /// rad/m²: the largest |d²θ/dS²| along it.
  double bend() const { return theta_bend_bound(curve_) / (length_ * length_); }

  /// Whether θ stays within [lo, hi] along it: as a Bézier curve its control points are
  /// θ₀, θ₀ + m₀/3, θ₁ − m₁/3, θ₁ (m the slopes in s), and it stays within them.
  bool within(double lo, double hi) const {
    const double delta = curve_.end.z() - curve_.start.z();
    for (const double control : {curve_.start.z() + (delta + curve_.theta.bend_in) / 3.0,
                                 curve_.end.z() - (delta + curve_.theta.bend_out) / 3.0})
      if (control < lo || control > hi) return false;
    return true;
  }

  double length() const { return length_; }

  /// Gives `piece`, from S0 to S1 along the window, θ of the window: its ends and slopes.
  void apply(Segment& piece, double s0, double s1) const {
    const PathDerivatives from = derivatives_along(curve_, s0 / length_);
    const PathDerivatives to = derivatives_along(curve_, s1 / length_);
    piece.start.z() = from.pose.z();
    piece.end.z() = s1 < length_ ? to.pose.z() : curve_.end.z();
    const double share = (s1 - s0) / length_;
    piece.theta = with_slopes(piece, share * from.first.z(), share * to.first.z());
  }

 private:
  Segment curve_;
  double length_;
};

/// How far into each move (at most `room`) the θ window of a join reaches: the window is
/// the join's own length `inner` (a blend's; 0 at a tangent join) from θ `theta_in` to
/// `theta_out` and w on either side, and must bend θ gently enough for the join's speed
/// limit `limit` to pass within kBendShare of α. None where the blend alone does; else the
/// least w that does (at least kLeastTangentReach at a tangent join, which has no length of
/// its own to carry θ), or `room` where none does.
double window_reach(double theta_in, double theta_out, double inner, double limit,
                    double rate_before, double rate_after, double room,
                    double angular_acceleration) {
  auto window = [&](double w) {
    return ThetaWindow(theta_in - rate_before * w, rate_before, theta_out + rate_after * w,
                       rate_after, inner + 2.0 * w);
  };
  const double allowed = kBendShare * angular_acceleration / (limit * limit);
  auto fits = [&](double w) { return inner + 2.0 * w > 0.0 && window(w).bend() <= allowed; };
  if (inner > 0.0 && fits(0.0)) return 0.0;
  if (!(room > kMinLength)) return 0.0;
  const double least = inner > 0.0 ? 0.0 : std::min(room, kLeastTangentReach);
  if (fits(least)) return least;
  if (!fits(room)) return room;
  double lo = least, hi = room;
  for (int i = 0; i < kWindowBisections; ++i) (fits(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
  return hi;
}

/// A piece's speed limit with θ's bend: the angular acceleration along it is
/// v² · d²θ/dS² + dθ/dS · v̇; the bend may take kBendShare of the limit α, and the speed is
/// lowered to where it takes no more. Records in `bending` what it takes at that speed.
void hold_theta_bend(Piece& piece, double angular_acceleration) {
  const double bend = theta_bend_bound(piece.geometry) / (piece.length * piece.length);
  if (!(bend > 0.0)) return;
  piece.limit = std::min(piece.limit, std::sqrt(kBendShare * angular_acceleration / bend));
  piece.bending = piece.limit * piece.limit * bend;
}

/// m/s: the speed limit of a programmed move: its feed and, in an arc, √(a r).
double move_limit(const PathMove& move, const PathSettings& settings) {
  const Segment& g = move.geometry;
  if (g.kind != SegmentKind::arc) return move.feed;
  const double r =
      std::min((g.start.head<2>() - g.center).norm(), (g.end.head<2>() - g.center).norm());
  return std::min(move.feed, std::sqrt(settings.acceleration * r));
}

double duration_of(std::vector<Piece> pieces, const PathSettings& settings);
std::vector<Piece> pieces_of(std::span<const PathMove> moves, const PathSettings& settings,
                             CornerChoice choice);

/// Whether the two moves `a`, `b` alone, from rest to rest, take less time stopped at the
/// corner between them than blended there: where θ's own acceleration sets the pace (its rate
/// reversing, or changing severalfold), the window's bend lowers the feed's acceleration over
/// a long stretch, and a stop can be quicker. Judged on the two moves alone (a cheap, local
/// choice; with neighbours the speeds into and out of them differ).
bool stopping_is_faster(const PathMove& a, const PathMove& b, const PathSettings& settings) {
  PathMove two[] = {a, b};
  two[1].blend_tolerance = 0.0;
  const double blended = duration_of(pieces_of(two, settings, CornerChoice::blend), settings);
  two[0].blend_tolerance = 0.0;
  const double stopped = duration_of(pieces_of(two, settings, CornerChoice::blend), settings);
  return stopped < blended;
}

/// The pieces of `moves`: lines trimmed where a corner is blended, blend arcs between them,
/// θ carried across each blended corner, and each tangent join where dθ/dS changes, by its
/// window (ThetaWindow). With CornerChoice::faster a corner whose window reaches into the
/// moves is blended only where its two moves alone take less time blended than stopped there.
std::vector<Piece> pieces_of(std::span<const PathMove> moves, const PathSettings& settings,
                             CornerChoice choice) {
  const std::size_t n = moves.size();
  std::vector<double> length(n), rate(n), trim_start(n, 0.0), trim_end(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    length[i] = path_length(moves[i].geometry);
    rate[i] = turn_rate(moves[i].geometry, length[i]);
  }
  struct Join {
    bool stop = true;
    std::optional<Piece> blend;
    bool tangent_window = false;  ///< a tangent join where dθ/dS changes: a window, no blend
    double reach = 0.0;           ///< m: how far θ's window reaches into both moves
  };
  std::vector<Join> joins(n);  // joins[i]: between move i and i + 1 (the last: the end)
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Segment& a = moves[i].geometry;
    const Segment& b = moves[i + 1].geometry;
    if (!(moves[i].blend_tolerance > 0.0)) continue;
    const Eigen::Vector2d out = travel_direction(a, true), in = travel_direction(b, false);
    const double turn = std::atan2(out.x() * in.y() - out.y() * in.x(), out.dot(in));
    if (std::abs(turn) < kTangentAngle) {
      // Where dθ/dS changes, θ's window below carries it across; where that has no room,
      // the path stops here.
      joins[i].stop = false;
      joins[i].tangent_window = std::abs(rate[i] - rate[i + 1]) > kSameTurnRate;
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
    trim_end[i] = corner->cut_before;
    trim_start[i + 1] = corner->cut_after;
    joins[i].stop = false;
    joins[i].blend = blend;
  }
  // θ's windows, each within half of the trimmed moves next to it; a corner where θ would
  // leave the range of its two moves' C words is not blended, and a tangent join whose
  // window has no room is not carried across (an exact stop instead).
  auto trimmed = [&](std::size_t i) { return length[i] - trim_start[i] - trim_end[i]; };
  for (std::size_t i = 0; i + 1 < n; ++i) {
    Join& join = joins[i];
    const bool windowed =
        join.blend ? !(rate[i] == 0.0 && rate[i + 1] == 0.0) : join.tangent_window;
    if (!windowed) continue;
    // Less kMinLength, so that the two windows on a move are cut from it apart.
    const double room = 0.5 * std::min(trimmed(i), trimmed(i + 1)) - kMinLength;
    // At a tangent join the window reaches w either side of the join from the programmed θ
    // there (it has no length of its own), and lets the slower of the two moves' limits
    // through.
    const double theta_in = join.blend ? join.blend->geometry.start.z() : moves[i].geometry.end.z();
    const double theta_out = join.blend ? join.blend->geometry.end.z() : theta_in;
    const double inner = join.blend ? join.blend->length : 0.0;
    const double limit =
        join.blend ? join.blend->limit
                   : std::min(move_limit(moves[i], settings), move_limit(moves[i + 1], settings));
    join.reach = window_reach(theta_in, theta_out, inner, limit, rate[i], rate[i + 1], room,
                              settings.angular_acceleration);
    const Segment& a = moves[i].geometry;
    const Segment& b = moves[i + 1].geometry;
    const auto [lo, hi] = std::minmax({a.start.z(), a.end.z(), b.end.z()});
    const ThetaWindow window(theta_in - rate[i] * join.reach, rate[i],
                             theta_out + rate[i + 1] * join.reach, rate[i + 1],
                             inner + 2.0 * join.reach);
    const bool no_room = !join.blend && !(join.reach > kMinLength);
    if (no_room || !window.within(lo, hi) ||
        (choice == CornerChoice::faster && join.blend && join.reach > kMinLength &&
         stopping_is_faster(moves[i], moves[i + 1], settings))) {
      join = Join{};
      trim_end[i] = trim_start[i + 1] = 0.0;
    }
  }
  std::vector<Piece> pieces;
  // What each piece is: a move's part in the window of the corner after it (or before it),
  // the rest of a move, a blend.
  enum class Role : std::uint8_t { move, window_tail, window_head, blend };
  std::vector<Role> roles;
  std::vector<std::size_t> join_at(n, 0);  // the index of the piece after move i's parts
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& g = moves[i].geometry;
    Piece p;
    p.geometry = part_of(g, length[i], trim_start[i], length[i] - trim_end[i]);
    // Ending exactly where the blends start and end: on an arc whose radius changes along it
    // (rounded I J) they are on its circle at the corner, not where the fraction lands.
    if (i > 0 && joins[i - 1].blend) p.geometry.start = joins[i - 1].blend->geometry.end;
    if (joins[i].blend) p.geometry.end = joins[i].blend->geometry.start;
    p.length = path_length(p.geometry);
    p.limit = move_limit(moves[i], settings);
    p.stop_after = joins[i].stop;
    // The parts of the move in the windows of the corners before and after it.
    const double head = i > 0 ? joins[i - 1].reach : 0.0, tail = joins[i].reach;
    std::vector<double> at{0.0};
    const bool has_head = head > kMinLength && head < p.length - kMinLength;
    if (has_head) at.push_back(head);
    const bool has_tail = tail > kMinLength && p.length - tail > at.back() + kMinLength;
    if (has_tail) at.push_back(p.length - tail);
    at.push_back(p.length);
    const std::vector<Piece> parts = cut_at(p, at);
    for (std::size_t c = 0; c < parts.size(); ++c) {
      const Piece& part = parts[c];
      if (part.length > kMinLength) {
        pieces.push_back(part);
        roles.push_back(c == 0 && has_head                  ? Role::window_head
                        : c + 1 == parts.size() && has_tail ? Role::window_tail
                                                            : Role::move);
      } else if (!pieces.empty()) {
        pieces.back().stop_after = pieces.back().stop_after || part.stop_after;
      }
    }
    join_at[i] = pieces.size();
    if (joins[i].blend) {
      pieces.push_back(*joins[i].blend);
      roles.push_back(Role::blend);
    }
  }
  if (!pieces.empty()) pieces.back().stop_after = true;
  // θ along each window, from the programmed θ where it starts to where it ends: the blend
  // (if any) and the parts of the moves next to it in the window.
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const bool windowed =
        joins[i].blend ? !(rate[i] == 0.0 && rate[i + 1] == 0.0) : joins[i].tangent_window;
    if (!windowed) continue;
    std::size_t first = join_at[i], last = join_at[i] + (joins[i].blend ? 1 : 0);
    if (first > 0 && roles[first - 1] == Role::window_tail) --first;
    if (last < pieces.size() && roles[last] == Role::window_head) ++last;
    if (first == last) continue;
    double total = 0.0;
    for (std::size_t k = first; k < last; ++k) total += pieces[k].length;
    const ThetaWindow window(pieces[first].geometry.start.z(), rate[i],
                             pieces[last - 1].geometry.end.z(), rate[i + 1], total);
    double along = 0.0;
    for (std::size_t k = first; k < last; ++k) {
      window.apply(pieces[k].geometry, along, along + pieces[k].length);
      along += pieces[k].length;
      hold_theta_bend(pieces[k], settings.angular_acceleration);
    }
  }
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

/// The feed of pieces that come to rest only at the end: fastest under |v̇| ≤ each piece's
/// acceleration and each piece's limit, from rest to rest, as phases of constant acceleration.
std::vector<Phase> feed_of(std::span<const Piece> pieces) {
  const std::size_t n = pieces.size();
  std::vector<double> join(n + 1, 0.0);  // speed at the start of piece k
  for (std::size_t k = 1; k < n; ++k) join[k] = std::min(pieces[k - 1].limit, pieces[k].limit);
  auto reach = [&](double from, const Piece& p) {
    return std::sqrt(from * from + 2.0 * p.acceleration * p.length);
  };
  for (std::size_t k = n; k-- > 1;) join[k] = std::min(join[k], reach(join[k + 1], pieces[k]));
  for (std::size_t k = 1; k < n; ++k)
    join[k] = std::min(join[k], reach(join[k - 1], pieces[k - 1]));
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
    const double a = pieces[k].acceleration;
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
/// one: piece j's limit v_j, and its acceleration, also hold within v_j · window of it. The
/// smoothed position is the average of the unsmoothed positions over the window; crossing v_j ·
/// window at v_j or less takes the whole window, so while the smoothed position is on piece j every
/// unsmoothed speed it averages is at most v_j, and every acceleration it averages (the smoothed
/// acceleration is their mean) is within piece j's. First the pieces are cut where that reach
/// ends inside them, so that only the part within it is lowered.
std::vector<Piece> lower_limits(const std::vector<Piece>& pieces, double window) {
  const std::size_t n = pieces.size();
  std::vector<double> begin(n + 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) begin[k + 1] = begin[k] + pieces[k].length;
  double fastest = 0.0;
  for (const Piece& p : pieces) fastest = std::max(fastest, p.limit);
  const double farthest = fastest * window;
  // How far into each piece, from its start and from its end, a slower piece reaches, and
  // (apart, so that a long reach does not carry a short one's lower speed) one of a lower
  // acceleration.
  std::vector<Piece> cut;
  for (std::size_t k = 0; k < n; ++k) {
    double head = 0.0, tail = 0.0, head_a = 0.0, tail_a = 0.0;
    for (std::size_t j = k; j-- > 0 && begin[k] - begin[j + 1] < farthest;) {
      const double reach = pieces[j].limit * window - (begin[k] - begin[j + 1]);
      if (pieces[j].limit < pieces[k].limit) head = std::max(head, reach);
      if (pieces[j].acceleration < pieces[k].acceleration) head_a = std::max(head_a, reach);
    }
    for (std::size_t j = k + 1; j < n && begin[j] - begin[k + 1] < farthest; ++j) {
      const double reach = pieces[j].limit * window - (begin[j] - begin[k + 1]);
      if (pieces[j].limit < pieces[k].limit) tail = std::max(tail, reach);
      if (pieces[j].acceleration < pieces[k].acceleration) tail_a = std::max(tail_a, reach);
    }
    const Piece& p = pieces[k];
    std::vector<double> at{0.0};
    // From the start: the heads, then where the tails begin; each cut a part longer than
    // kMinLength.
    for (const double x : {std::min(head, head_a), std::max(head, head_a),
                           p.length - std::max(tail, tail_a), p.length - std::min(tail, tail_a)})
      if (x > at.back() + kMinLength && x < p.length - kMinLength) at.push_back(x);
    at.push_back(p.length);
    for (const Piece& part : cut_at(p, at)) cut.push_back(part);
  }
  std::vector<double> from(cut.size() + 1, 0.0), limit(cut.size()), acceleration(cut.size());
  for (std::size_t k = 0; k < cut.size(); ++k) {
    from[k + 1] = from[k] + cut[k].length;
    limit[k] = cut[k].limit;
    acceleration[k] = cut[k].acceleration;
  }
  auto lower = [&](Piece& piece, std::size_t j) {
    piece.limit = std::min(piece.limit, limit[j]);
    piece.acceleration = std::min(piece.acceleration, acceleration[j]);
  };
  for (std::size_t j = 0; j < cut.size(); ++j) {
    // Less the length the cuts above are exact to: a piece that starts where the reach
    // ends is not in it.
    const double reach = limit[j] * window - kMinLength;
    for (std::size_t k = j; k-- > 0 && from[k + 1] > from[j] - reach;) lower(cut[k], j);
    for (std::size_t k = j + 1; k < cut.size() && from[k] < from[j + 1] + reach; ++k)
      lower(cut[k], j);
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

/// Each piece's acceleration: the path's, and where θ turns dθ/dS · v̇ within what the
/// piece's bend leaves of the angular acceleration.
void set_accelerations(std::vector<Piece>& pieces, const PathSettings& settings) {
  for (Piece& p : pieces) {
    p.acceleration = settings.acceleration;
    const double rate = theta_slope_bound(p.geometry) / p.length;
    if (rate > 0.0)
      p.acceleration = std::min(p.acceleration, (settings.angular_acceleration - p.bending) / rate);
  }
}

/// Calls `use(stretch, feed)` for each stretch of `pieces` between two stops, each on its own
/// from rest to rest: its pieces with the limits lowered for the smoothing, and its feed.
template <class Use>
void for_each_stretch(const std::vector<Piece>& pieces, const PathSettings& settings, Use&& use) {
  std::size_t first = 0;
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    if (!pieces[k].stop_after) continue;
    const std::vector<Piece> programmed(pieces.begin() + static_cast<std::ptrdiff_t>(first),
                                        pieces.begin() + static_cast<std::ptrdiff_t>(k + 1));
    first = k + 1;
    const std::vector<Piece> stretch = lower_limits(programmed, settings.smoothing_time);
    use(stretch, SmoothedFeed(feed_of(stretch), settings.smoothing_time));
  }
}

/// s: how long the motion along `pieces` (their accelerations not yet set) takes: the
/// duration of the segments plan_continuous_path cuts from them.
double duration_of(std::vector<Piece> pieces, const PathSettings& settings) {
  set_accelerations(pieces, settings);
  double total = 0.0;
  for_each_stretch(pieces, settings, [&](const std::vector<Piece>&, const SmoothedFeed& feed) {
    total += feed.duration();
  });
  return total;
}

}  // namespace

std::vector<Segment> plan_continuous_path(std::span<const PathMove> moves,
                                          const PathSettings& settings, CornerChoice choice) {
  std::vector<Segment> out;
  if (moves.empty()) return out;
  std::vector<Piece> all = pieces_of(moves, settings, choice);
  set_accelerations(all, settings);
  for_each_stretch(all, settings, [&](const std::vector<Piece>& stretch, const SmoothedFeed& feed) {
    for (const Segment& s : segments_of(stretch, feed)) out.push_back(s);
  });
  return out;
}

}  // namespace archi
