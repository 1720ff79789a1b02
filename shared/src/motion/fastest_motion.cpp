#include "archi/motion/fastest_motion.hpp"

#include "archi/trajectory/time_optimal_feed.hpp"

namespace archi {

double FastestMotion::duration() const {
  double t = 0.0;
  for (const Segment& s : segments) t += s.duration;
  return t;
}

FastestMotion fastest_motion(const Machine& machine, const ControlSettings& control,
                             const Segment& path, double smoothing_time) {
  constexpr int kTries = 5;
  constexpr double kStep = 0.02;  // of the force limit, per try
  FeedHeadroom headroom;
  FastestMotion out;
  for (int attempt = 0; attempt < kTries; ++attempt) {
    std::vector<Segment> motion =
        time_optimal_motion(machine, control, path, smoothing_time, headroom);
    out.verdict = check_plan(machine, control, motion);
    out.force_headroom = headroom.force;
    const bool at_a_limit = out.verdict.code == PlanRefusal::drive_force ||
                            out.verdict.code == PlanRefusal::drive_speed;
    if (out.verdict.ok) {
      out.segments = std::move(motion);
      return out;
    }
    if (!at_a_limit) return out;
    headroom.force -= kStep;
    headroom.speed -= kStep / 2.0;
  }
  return out;
}

}  // namespace archi
