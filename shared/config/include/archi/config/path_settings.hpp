#pragma once
// How the program planner joins feed moves into a continuous path ([motion] in the
// configuration; docs/continuous-path.md), and how fast a move goes.
#include <cstdint>

namespace archi {

/// Where a motion's feed comes from ([motion] feed_planning).
enum class FeedPlanning : std::uint8_t {
  programmed = 0,    ///< the duration or feed an operator or a program wrote
  time_optimal = 1,  ///< as fast as the drives allow (trajectory/time_optimal_feed.hpp)
};

struct PathSettings {
  /// Feed moves blend into each other (G64) unless a program says G61; false: exact stops.
  bool blend = true;
  /// m: the largest distance of a blended corner from the programmed path when a program's G64
  /// gives no P.
  double blend_tolerance = 0.02e-3;
  /// m/s²: the largest acceleration of C along the path, and separately across it in a curve.
  double acceleration = 1.0;
  /// s: the feed's acceleration changes linearly over this time (jerk ≤ acceleration / time).
  double smoothing_time = 0.02;
  /// rad/s²: the largest angular acceleration of θ when it turns along the path.
  double angular_acceleration = 10.0;
  /// "programmed" (default) or "time-optimal": archi-sim plans its move time-optimally under
  /// each strategy (docs/time-optimal-feed.md).
  FeedPlanning feed_planning = FeedPlanning::programmed;
};

}  // namespace archi
