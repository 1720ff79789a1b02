#include "archi/trajectory/time_optimal_feed.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

std::string at(double s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "at %.1f %% of the path", 100.0 * s);
  return buf;
}

// One point of the grid: where along the path, the path's derivatives there with respect to
// s, and the largest x the programmed feed allows.
struct GridPoint {
  double s = 0.0;
  PathDerivatives d;
  double max_state = std::numeric_limits<double>::infinity();
  FeedLimit max_state_limit = FeedLimit::programmed_feed;  ///< what sets max_state
};

// Each point's constraints in (u, x), λ eliminated; with feed changes, √x's tangents at
// `states` (one x per point) or, without them, at the speed limit's x.
std::vector<FeedConstraints> grid_rows(const Machine& machine, const std::vector<GridPoint>& grid,
                                       const FeedPlanOptions& options, double force_limit,
                                       double speed_limit, const std::vector<double>* states) {
  std::vector<FeedConstraints> rows(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    FeedChange change = options.feed_change;
    // x₀ = 0 would make the tangent vertical; a hair above it keeps the previous x feasible.
    if (states != nullptr) change.tangent_state = std::max((*states)[i], 1e-12);
    FeedConstraints raw;
    if (!feed_constraints(machine, options.strategy, options.preload, grid[i].d, force_limit,
                          speed_limit, &raw, change))
      throw FeedPlanError("feed plan: " + at(grid[i].s) +
                          " an arm cannot reach the path, J_m is singular or the drives do not "
                          "move; plan a path inside the workspace that moves");
    if (grid[i].max_state < raw.max_state)
      raw.add({0.0, 1.0, 0.0, grid[i].max_state, grid[i].max_state_limit, -1, -1, 0});
    rows[i] = eliminate_internal_force(raw);
  }
  return rows;
}

// One TOPP-RA pass over the grid's rows; Δ_i = s_{i+1} − s_i, 0 across a join.
FeedPlan plan_on_rows(const std::vector<FeedConstraints>& rows,
                      const std::vector<GridPoint>& grid) {
  const std::size_t size = rows.size();
  auto step = [&](std::size_t i) { return grid[i + 1].s - grid[i].s; };

  // Backward pass (TOPP-RA Algorithm 1): K_N = [0, 0] (the motion ends at rest).
  std::vector<FeedInterval> controllable(size);
  controllable[size - 1] = {0.0, 0.0};
  for (std::size_t i = size - 1; i-- > 0;) {
    FeedInterval states;
    if (!feasible_states(rows[i], step(i), controllable[i + 1], &states))
      throw FeedPlanError("feed plan: " + at(grid[i].s) +
                          " no feed can stop in time within the limits (even at rest the drives "
                          "would exceed their force limit, or the grid is too coarse); raise the "
                          "force limit or refine the grid");
    controllable[i] = {std::max(0.0, states.lo), states.hi};
  }
  if (controllable[0].lo > 0.0)
    throw FeedPlanError("feed plan: the path cannot start from rest within the limits");

  // Forward pass (TOPP-RA Algorithm 2): the greedy largest u that stays controllable.
  FeedPlan plan;
  plan.points.resize(size);
  double x = 0.0, t = 0.0;
  for (std::size_t i = 0; i < size; ++i) {
    FeedSample& p = plan.points[i];
    p.s = grid[i].s;
    p.rate = std::sqrt(x);
    p.time = t;
    if (i + 1 == size) {
      p.acceleration = plan.points[i - 1].acceleration;
      break;
    }
    const FeedInterval range = acceleration_range(rows[i], x);
    const double delta = step(i);
    if (!(delta > 0.0)) {  // a join: the same s and ṡ on its other side
      p.acceleration = std::clamp(0.0, range.lo, std::max(range.lo, range.hi));
      continue;
    }
    const FeedInterval& next = controllable[i + 1];
    const double reach_hi = (next.hi - x) / (2.0 * delta), reach_lo = (next.lo - x) / (2.0 * delta);
    // Rounding may leave the state a hair outside K_i: the nearest u then.
    const double u = std::max(std::min(range.hi, reach_hi), std::min(range.lo, reach_lo));
    p.acceleration = u;
    const double x_next = std::max(0.0, x + 2.0 * delta * u);
    const double root_sum = std::sqrt(x) + std::sqrt(x_next);
    if (!(root_sum > 0.0))
      throw FeedPlanError("feed plan: " + at(p.s) + " the feed stays at rest; refine the grid");
    t += 2.0 * delta / root_sum;  // constant u: Δt = 2Δ / (ṡ_i + ṡ_{i+1})
    x = x_next;
  }
  plan.duration = t;

  // The tightest row at each point's (u, x), for a display of what binds.
  for (std::size_t i = 0; i < size; ++i) {
    FeedSample& p = plan.points[i];
    const double xs = p.rate * p.rate;
    double least = std::numeric_limits<double>::infinity();
    for (int r = 0; r < rows[i].count; ++r) {
      const FeedRow& row = rows[i].rows[static_cast<std::size_t>(r)];
      if (row.limit == FeedLimit::none) continue;
      const double slack = row.bound - row.u * p.acceleration - row.x * xs;
      if (slack < least) {
        least = slack;
        p.limit = row.limit;
        p.drive = row.drive;
        p.other = row.other;
      }
    }
  }
  return plan;
}

// TOPP-RA over `grid`, again with the tangents at the plan's ṡ² where there are feed changes.
FeedPlan plan_on_grid(const Machine& machine, const std::vector<GridPoint>& grid,
                      const FeedPlanOptions& options) {
  const double force_limit =
      options.force_limit > 0.0 ? options.force_limit : machine.limits.drive_force;
  const double speed_limit =
      options.speed_limit > 0.0 ? options.speed_limit : machine.limits.drive_speed;
  if (force_limit > machine.limits.drive_force || speed_limit > machine.limits.drive_speed)
    throw FeedPlanError("feed plan: the force and speed limits may not exceed the machine's");
  if (!(options.feed_change.rate >= 0.0) || !(options.feed_change.slack >= 0.0))
    throw FeedPlanError("feed plan: the feed change's rate and slack must be 0 or more");
  FeedPlan plan =
      plan_on_rows(grid_rows(machine, grid, options, force_limit, speed_limit, nullptr), grid);
  if (!(options.feed_change.rate > 0.0)) return plan;
  for (int pass = 0; pass < options.tangent_passes; ++pass) {
    std::vector<double> states(plan.points.size());
    for (std::size_t i = 0; i < states.size(); ++i)
      states[i] = plan.points[i].rate * plan.points[i].rate;
    FeedPlan next =
        plan_on_rows(grid_rows(machine, grid, options, force_limit, speed_limit, &states), grid);
    const bool gained = next.duration < plan.duration * (1.0 - 1e-4);
    if (next.duration <= plan.duration) plan = std::move(next);
    if (!gained) break;
  }
  return plan;
}

// The smoothed motion runs at each instant the plan's average ṡ over the last τ
// (chain_feed_segments). Along a ramp that average is close to the plan's ṡ at the same point,
// but where the plan dips for less than τ (a small blend's curvature between two long pieces)
// the motion arrives faster than planned. So each interior dip of `first` (a point slower than
// both its neighbours, the run's rest ends excepted) caps every point within τ of it, in
// first's time, at its ṡ: a second plan under these caps runs no faster than the dip over the
// τ around it, and the average there is at most the dip's ṡ. Each cap keeps the dip's limit.
void cap_near_dips(std::vector<GridPoint>& grid, const FeedPlan& first, double tau) {
  const std::vector<FeedSample>& p = first.points;
  if (p.size() != grid.size()) throw FeedPlanError("feed plan: a grid point without its plan");
  for (std::size_t d = 1; d + 1 < p.size(); ++d) {
    const bool dip = p[d].rate <= p[d - 1].rate && p[d].rate <= p[d + 1].rate &&
                     (p[d].rate < p[d - 1].rate || p[d].rate < p[d + 1].rate);
    // A plan at rest inside the run (where no feed but 0 keeps the limits) is left as it is.
    if (!dip || !(p[d].rate > 0.0)) continue;
    const double cap = p[d].rate * p[d].rate;
    auto lower = [&](std::size_t i) {
      if (cap < grid[i].max_state) {
        grid[i].max_state = cap;
        grid[i].max_state_limit = p[d].limit;
      }
    };
    for (std::size_t i = d; i-- > 0 && p[i].time >= p[d].time - tau;) lower(i);
    for (std::size_t i = d + 1; i < p.size() && p[i].time <= p[d].time + tau; ++i) lower(i);
  }
}

// A segment's share of the chain's s: its XY length plus 0.1 m per radian of θ.
double weight(const Segment& segment) {
  return path_length(segment) + 0.1 * std::abs(segment.end.z() - segment.start.z());
}

}  // namespace

FeedPlan plan_time_optimal_feed(const Machine& machine, const Segment& path,
                                const FeedPlanOptions& options) {
  const int n = options.intervals;
  if (n < 2) throw FeedPlanError("feed plan: at least 2 grid intervals, not " + std::to_string(n));
  std::vector<GridPoint> grid(static_cast<std::size_t>(n) + 1);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    grid[i].s = static_cast<double>(i) / n;
    grid[i].d = derivatives_along(path, grid[i].s);
  }
  return plan_on_grid(machine, grid, options);
}

FeedPlan plan_time_optimal_chain(const Machine& machine, std::span<const Segment> chain,
                                 std::span<const FeedCap> caps, const FeedPlanOptions& options) {
  if (chain.empty()) throw FeedPlanError("feed plan: a chain of at least one segment");
  if (!caps.empty() && caps.size() != chain.size())
    throw FeedPlanError("feed plan: one cap per segment of the chain, or none");
  double total = 0.0;
  for (const Segment& seg : chain) {
    if (!(weight(seg) > 0.0))
      throw FeedPlanError("feed plan: a segment of the chain that does not move (line " +
                          std::to_string(seg.source_line) + "); leave it out of the chain");
    total += weight(seg);
  }
  const double intervals = std::max(static_cast<double>(options.intervals), total / 1e-3);
  std::vector<double> segment_ends;
  std::vector<GridPoint> grid;
  double from = 0.0;
  for (std::size_t k = 0; k < chain.size(); ++k) {
    const double share = weight(chain[k]) / total;
    const double to = k + 1 == chain.size() ? 1.0 : from + share;
    const int n = std::max(2, static_cast<int>(std::ceil(intervals * share)));
    const double w = to - from;
    for (int i = 0; i <= n; ++i) {
      const double sigma = static_cast<double>(i) / n;
      GridPoint p;
      p.s = from + sigma * w;
      p.d = derivatives_along(chain[k], sigma);
      p.d.first /= w;  // d/ds = (1/w) d/dσ
      p.d.second /= w * w;
      if (!caps.empty()) {
        const double xy = p.d.first.head<2>().norm(), turn = std::abs(p.d.first.z());
        if (xy > 0.0) p.max_state = std::min(p.max_state, std::pow(caps[k].speed / xy, 2));
        if (turn > 0.0) p.max_state = std::min(p.max_state, std::pow(caps[k].turn_rate / turn, 2));
      }
      grid.push_back(p);
    }
    segment_ends.push_back(to);
    from = to;
  }
  FeedPlan plan = plan_on_grid(machine, grid, options);
  if (options.smoothing_time > 0.0) {
    cap_near_dips(grid, plan, options.smoothing_time);
    plan = plan_on_grid(machine, grid, options);
  }
  plan.segment_ends = std::move(segment_ends);
  return plan;
}

FeedState feed_state(const FeedPlan& plan, double t) {
  const std::vector<FeedSample>& pts = plan.points;
  if (pts.empty() || t <= 0.0) return {};
  if (t >= plan.duration) return {1.0, 0.0, 0.0, plan.duration};
  // The interval holding t: its parabola s_i + ṡ_i d + u_i d² / 2, d = t − t_i.
  const auto after = std::upper_bound(
      pts.begin(), pts.end(), t, [](double time, const FeedSample& p) { return time < p.time; });
  const FeedSample& p = *(after - 1);
  const double d = t - p.time;
  return {p.s + p.rate * d + 0.5 * p.acceleration * d * d, p.rate + p.acceleration * d,
          p.acceleration, 0.0};
}

namespace {

// ∫₀ᵗ s dt of the plan (s = 0 before it, 1 after it), from the integrals up to each grid time.
class FeedIntegral {
 public:
  explicit FeedIntegral(const FeedPlan& plan) : plan_(plan), upto_(plan.points.size(), 0.0) {
    for (std::size_t i = 1; i < upto_.size(); ++i)
      upto_[i] = upto_[i - 1] + within(plan.points[i - 1], plan.points[i].time);
  }
  double operator()(double t) const {
    if (t <= 0.0) return 0.0;
    if (t >= plan_.duration) return upto_.back() + (t - plan_.duration);
    const auto after =
        std::upper_bound(plan_.points.begin(), plan_.points.end(), t,
                         [](double time, const FeedSample& p) { return time < p.time; });
    const auto i = static_cast<std::size_t>(after - plan_.points.begin()) - 1;
    return upto_[i] + within(plan_.points[i], t);
  }

 private:
  // ∫ from p.time to t of p's parabola.
  static double within(const FeedSample& p, double t) {
    const double d = t - p.time;
    return p.s * d + p.rate * d * d / 2.0 + p.acceleration * d * d * d / 6.0;
  }
  const FeedPlan& plan_;
  std::vector<double> upto_;
};

}  // namespace

std::vector<Segment> feed_segments(const Segment& path, const FeedPlan& plan, double smoothing_time,
                                   double knot_time) {
  return chain_feed_segments(std::span<const Segment>(&path, 1), plan, smoothing_time, knot_time);
}

std::vector<Segment> chain_feed_segments(std::span<const Segment> chain, const FeedPlan& plan,
                                         double smoothing_time, double knot_time) {
  if (plan.points.size() < 2 || !(plan.duration > 0.0))
    throw FeedPlanError("feed segments: a plan of at least one interval");
  if (!(smoothing_time > 0.0) || !(knot_time > 0.0))
    throw FeedPlanError("feed segments: the smoothing time and the knot time must be positive");
  if (plan.segment_ends.size() != chain.size())
    throw FeedPlanError("feed segments: the plan is of a chain of " +
                        std::to_string(plan.segment_ends.size()) + " segments, not " +
                        std::to_string(chain.size()));
  const double tau = smoothing_time, total = plan.duration + tau;
  const FeedIntegral integral(plan);
  // The moving average over [t − τ, t]: s_f = (S(t) − S(t − τ))/τ, ṡ_f = (s(t) − s(t − τ))/τ,
  // s̈_f = (ṡ(t) − ṡ(t − τ))/τ.
  auto smoothed = [&](double t) {
    if (t >= total) return FeedState{1.0, 0.0, 0.0, total};
    const FeedState now = feed_state(plan, t), before = feed_state(plan, t - tau);
    return FeedState{(integral(t) - integral(t - tau)) / tau, (now.s - before.s) / tau,
                     (now.rate - before.rate) / tau, t};
  };
  // The knots: every knot_time, and where s_f crosses a join (s_f rises: bisection). A knot
  // closer than a microsecond to a crossing gives way to it.
  struct Knot {
    double time;
    int join;  // the chain's segment that ends here, −1 for a knot in time
  };
  std::vector<Knot> knots;
  const auto count = static_cast<std::size_t>(std::ceil(total / knot_time));
  for (std::size_t k = 1; k < count; ++k)
    knots.push_back({total * static_cast<double>(k) / static_cast<double>(count), -1});
  for (std::size_t j = 0; j + 1 < chain.size(); ++j) {
    double lo = 0.0, hi = total;
    for (int it = 0; it < 80 && hi - lo > 1e-12; ++it) {
      const double mid = 0.5 * (lo + hi);
      (smoothed(mid).s < plan.segment_ends[j] ? lo : hi) = mid;
    }
    knots.push_back({hi, static_cast<int>(j)});
  }
  knots.push_back({total, static_cast<int>(chain.size()) - 1});
  std::sort(knots.begin(), knots.end(), [](const Knot& a, const Knot& b) {
    return a.time < b.time || (a.time == b.time && a.join > b.join);
  });
  constexpr double kClosest = 1e-6;  // s
  std::vector<Knot> kept;
  for (const Knot& k : knots) {
    if (!kept.empty() && k.time - kept.back().time < kClosest) {
      if (k.join >= 0 && kept.back().join < 0) kept.back() = k;
      continue;
    }
    if (k.time < kClosest) continue;  // no knot at the start
    kept.push_back(k);
  }

  std::vector<Segment> out;
  out.reserve(kept.size());
  FeedState a = smoothed(0.0);
  double t0 = 0.0;
  for (const Knot& knot : kept) {
    // At a join, s is the join's exactly (the bisection's s_f is within 1e-12 s of it).
    FeedState b = smoothed(knot.time);
    if (knot.join >= 0) b.s = plan.segment_ends[static_cast<std::size_t>(knot.join)];
    // The chain's segment this part lies on: the one holding its middle.
    const double middle = 0.5 * (a.s + b.s);
    const auto k = static_cast<std::size_t>(std::min<std::ptrdiff_t>(
        std::upper_bound(plan.segment_ends.begin(), plan.segment_ends.end(), middle) -
            plan.segment_ends.begin(),
        static_cast<std::ptrdiff_t>(chain.size()) - 1));
    const Segment& path = chain[k];
    const double begin = k == 0 ? 0.0 : plan.segment_ends[k - 1],
                 width = plan.segment_ends[k] - begin;
    const double step = knot.time - t0, length = b.s - a.s;
    const Pose from = out.empty() ? chain.front().start : out.back().end;
    const Pose to = knot.join >= 0 ? chain[static_cast<std::size_t>(knot.join)].end
                                   : pose_along(path, (b.s - begin) / width);
    Segment seg = path.kind == SegmentKind::arc
                      ? arc_segment(from, to, path.center, path.direction, step, Profile::path)
                      : line_segment(from, to, step, Profile::path);
    // σ = (s − s_a)/(s_b − s_a), τ = t/T: dσ/dτ = ṡ T / (s_b − s_a), d²σ/dτ² = s̈ T² / (s_b − s_a).
    seg.law = {a.rate * step / length, a.acceleration * step * step / length,
               b.rate * step / length, b.acceleration * step * step / length};
    seg.source_line = path.source_line;
    seg.spindle = path.spindle;
    seg.spindle_rpm = path.spindle_rpm;
    out.push_back(seg);
    a = b;
    t0 = knot.time;
  }
  return out;
}

FeedPlanOptions feed_plan_options(const Machine& machine, const ControlSettings& control,
                                  const FeedHeadroom& headroom) {
  FeedPlanOptions options;
  options.strategy = control.strategy;
  options.preload = control.preload;
  options.force_limit = headroom.force * machine.limits.drive_force;
  options.speed_limit = headroom.speed * machine.limits.drive_speed;
  options.feed_change = {control.feed_ramp_rate(), control.continuity_slack, 0.0};
  return options;
}

std::vector<Segment> time_optimal_motion(const Machine& machine, const ControlSettings& control,
                                         const Segment& path, double smoothing_time,
                                         const FeedHeadroom& headroom) {
  return feed_segments(
      path, plan_time_optimal_feed(machine, path, feed_plan_options(machine, control, headroom)),
      smoothing_time);
}

}  // namespace archi
