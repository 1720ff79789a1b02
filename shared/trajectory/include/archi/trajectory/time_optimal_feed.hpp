#pragma once
// The fastest feed along a segment's path that every drive's speed and force limit allow
// under a force distribution strategy: TOPP-RA (Pham & Pham, IEEE T-RO 34(3) 2018) on a grid
// of path points, each point's constraints those of feed_constraints.hpp. Under the minimum
// infinity norm λ is free at every point, so the same path is planned faster within the same
// force limit (docs/time-optimal-feed.md). Not real-time: the planner runs before a motion.
#include <limits>
#include <span>
#include <stdexcept>
#include <vector>

#include "archi/config/control_settings.hpp"
#include "archi/distribution/force_distribution.hpp"
#include "archi/model/machine.hpp"
#include "archi/trajectory/feed_constraints.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi {

/// A path the planner cannot parameterise: says where and why.
class FeedPlanError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct FeedPlanOptions {
  Strategy strategy = Strategy::min_infinity;
  double preload = 0.0;    ///< N: P of the two-arm strategy
  int intervals = 200;     ///< N: grid s_0 = 0 … s_N = 1, evenly spaced
  double force_limit = 0;  ///< N per drive; 0: the machine's
  double speed_limit = 0;  ///< m/s per drive; 0: the machine's
  /// The feed changes the plan must leave room for (feed_constraints.hpp), as the plan check
  /// covers them: `rate` 0 plans the programmed feed alone. Their √x terms are bounded by
  /// tangents at the previous pass's ṡ², for up to `tangent_passes` passes after the first.
  FeedChange feed_change;
  int tangent_passes = 4;
  /// plan_time_optimal_chain(): the τ the plan will be smoothed over (chain_feed_segments), or
  /// 0. Above 0 it plans twice, the second time with the points within τ of each dip of the
  /// first plan capped at the dip's ṡ, so that the smoothed motion does not arrive faster than
  /// the limits allow there (a small blend between two long pieces: the first plan slows for
  /// it over less than τ).
  double smoothing_time = 0.0;
};

/// The feed at one grid point.
struct FeedSample {
  double s = 0.0;             ///< fraction of the path
  double rate = 0.0;          ///< ṡ (1/s)
  double acceleration = 0.0;  ///< s̈ on [s_i, s_{i+1}] (1/s²); the last point repeats the one before
  double time = 0.0;          ///< s from the start
  FeedLimit limit = FeedLimit::none;  ///< the tightest constraint at (s̈, ṡ²) here
  int drive = -1, other = -1;         ///< its drives (0-based; −1 for none)
};

struct FeedPlan {
  std::vector<FeedSample> points;  ///< from rest to rest, s from 0 to 1
  double duration = 0.0;           ///< s
  /// The s where each segment of the path ends, the last 1 (a chain: one per segment).
  std::vector<double> segment_ends{1.0};
};

/// TOPP-RA: the controllable sets K_N = {0}, K_i = {x : some admissible u leads into K_{i+1}}
/// backwards (two 2-variable LPs per point), then forwards from x_0 = 0 the largest admissible
/// u that stays controllable, x_{i+1} = x_i + 2 Δ u_i. With feed changes, again with the
/// tangents of √x at the plan's ṡ²: each pass keeps the one before feasible, so none is slower,
/// and it stops when a pass gains less than 0.01 %. Throws FeedPlanError where the path leaves
/// the reach, the grid is too coarse or no feed can keep the limits (even at rest).
FeedPlan plan_time_optimal_feed(const Machine& machine, const Segment& path,
                                const FeedPlanOptions& options = {});

/// What a segment of a chain may not exceed: the program's F, or the rapid speed.
struct FeedCap {
  double speed = std::numeric_limits<double>::infinity();      ///< m/s of C in XY
  double turn_rate = std::numeric_limits<double>::infinity();  ///< rad/s of θ
};

/// TOPP-RA along a chain of segments that join without stopping (each starts where the one
/// before ends, in the direction it ends), from rest to rest, as one path s ∈ [0, 1]: each
/// segment a share of s in proportion to its length (XY, plus 0.1 m per radian of θ), at least
/// 2 grid intervals and one a millimetre (or `options.intervals` over the chain, if more), and
/// each join two grid points, one on either side, at the same s (the curvature may jump there).
/// `caps`: one per segment, or empty for none. Throws FeedPlanError as plan_time_optimal_feed().
FeedPlan plan_time_optimal_chain(const Machine& machine, std::span<const Segment> chain,
                                 std::span<const FeedCap> caps,
                                 const FeedPlanOptions& options = {});

/// The plan at time t: s, ṡ and s̈ of its interval's parabola (constant s̈ on each grid
/// interval, TOPP-RA's parameterisation); at rest before and after it.
struct FeedState {
  double s = 0.0, rate = 0.0, acceleration = 0.0;
  double time = 0.0;  ///< s
};
FeedState feed_state(const FeedPlan& plan, double t);

/// The plan as the core runs motions, smoothed so that it can be tracked: s(t) through a moving
/// average over `smoothing_time` τ (s_f(t) = (1/τ) ∫ s over [t − τ, t]), which keeps s̈ within
/// the plan's range and bounds the jerk by (s̈_max − s̈_min)/τ, at the price of τ more time
/// (docs/time-optimal-feed.md, "Smoothness"). Cut into Profile::path segments of about
/// `knot_time` along `path`, each the quintic Hermite polynomial through s_f's ṡ and s̈ at its
/// ends: velocity and acceleration continuous at every join, from rest to rest. The plan check
/// (motion/plan_check.hpp) checks it like any motion.
std::vector<Segment> feed_segments(const Segment& path, const FeedPlan& plan, double smoothing_time,
                                   double knot_time = 0.002);

/// The same for the plan of a chain (plan_time_optimal_chain()), cut also where the smoothed
/// motion passes from one segment of the chain to the next, so that every segment made lies on
/// one of the chain's.
std::vector<Segment> chain_feed_segments(std::span<const Segment> chain, const FeedPlan& plan,
                                         double smoothing_time, double knot_time = 0.002);

/// What a plan leaves to the controller, as fractions of the machine's limits
/// (docs/time-optimal-feed.md, "Headroom"): force for the PD's correction of the amplifiers' lag,
/// speed for the instants between grid points.
struct FeedHeadroom {
  double force = 0.93;
  double speed = 0.97;
};

/// The planner's options for `control`'s strategy and preload within `headroom` of `machine`'s
/// limits, leaving room for every feed change the plan check covers (control.feed_ramp_time).
FeedPlanOptions feed_plan_options(const Machine& machine, const ControlSettings& control,
                                  const FeedHeadroom& headroom = {});

/// The fastest motion along `path` (its duration and law ignored) under `control`'s strategy
/// and preload within `headroom`, smoothed over `smoothing_time` (s): plan_time_optimal_feed()
/// then feed_segments(). Throws FeedPlanError.
std::vector<Segment> time_optimal_motion(const Machine& machine, const ControlSettings& control,
                                         const Segment& path, double smoothing_time,
                                         const FeedHeadroom& headroom = {});

}  // namespace archi
