#include "archi/motion/fastest_motion.hpp"

namespace archi {

double FastestMotion::duration() const { return motion_duration(segments); }

FastestMotion fastest_within_check(
    const Machine& machine, const ControlSettings& control,
    const std::function<std::vector<Segment>(const FeedHeadroom& headroom)>& plan,
    const PlanCheckOptions& options) {
  constexpr int kTries = 5;
  constexpr double kStep = 0.02;  // of the force limit, per try
  FeedHeadroom headroom;
  FastestMotion out;
  for (int attempt = 0; attempt < kTries; ++attempt) {
    out.segments = plan(headroom);
    out.verdict = check_plan(machine, control, out.segments, options);
    out.force_headroom = headroom.force;
    const bool at_a_limit = out.verdict.code == PlanRefusal::drive_force ||
                            out.verdict.code == PlanRefusal::drive_speed;
    if (out.verdict.ok || !at_a_limit) return out;
    headroom.force -= kStep;
    headroom.speed -= kStep / 2.0;
  }
  return out;
}

FastestMotion fastest_motion(const Machine& machine, const ControlSettings& control,
                             const Segment& path, double smoothing_time) {
  FeedPlan plan;
  FastestMotion out = fastest_within_check(machine, control, [&](const FeedHeadroom& headroom) {
    plan = plan_time_optimal_feed(machine, path, feed_plan_options(machine, control, headroom));
    return feed_segments(path, plan, smoothing_time);
  });
  out.plan = std::move(plan);
  return out;
}

}  // namespace archi
