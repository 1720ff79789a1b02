#pragma once
// How the Cartesian controller is tuned: what a control engineer changes in the
// machine configuration's [control] table.
#include <array>

#include "archi/distribution/force_distribution.hpp"

namespace archi {

/// The fastest a trajectory is followed: an operator's feed override runs from 0 to this
/// ratio (150 %). The core grants above 1 only what a motion's plan check covered
/// (PlanCheckOptions::highest_feed, PlanVerdict::feed_limit).
inline constexpr double kMaxFeedOverride = 1.5;

struct ControlSettings {
  double period = 0.0005;  ///< s: the 2 kHz control tick
  /// Cartesian PD gains on e = x_d − x: [N/m, N/m, N·m/rad] and [N·s/m, N·s/m, N·m·s/rad].
  std::array<double, 3> kp{3.0e5, 2.0e5, 1.0e3};
  std::array<double, 3> kd{3.5e3, 2.5e3, 9.0};
  /// Add the model's force for the desired acceleration and the drives' friction.
  bool feedforward = true;
  Strategy strategy = Strategy::min_infinity;
  double preload = 0.0;  ///< N: P of the two-arm strategy
  double continuity_slack = ForceDistribution::kDefaultContinuitySlack;  ///< N
  /// N per tick: the most λ of the minimum infinity norm changes from one tick to the next
  /// while the force limit allows it (docs/model.md, "Continuity"); 0: no bound.
  double lambda_rate = ForceDistribution::kDefaultLambdaRate;
  double strategy_blend_time = 0.05;  ///< s: a strategy change blends over this time
  /// s for the feed to ramp between 0 and 1 (100 %): pause, resume, feed override changes,
  /// program stop and every controlled stop (e-stop, console lost, shutdown); from 150 % a
  /// stop takes 1.5 times this. The plan check includes the forces of that ramp anywhere
  /// along a motion.
  double feed_ramp_time = 0.1;
  /// |ḟ| of that ramp (1/s).
  [[nodiscard]] double feed_ramp_rate() const { return 1.0 / feed_ramp_time; }
  double following_error = 0.005;  ///< m: |e_x| or |e_y| above this latches a fault
  double following_error_theta = 0.03490658503988659;  ///< rad (2°)
};

}  // namespace archi
