#include "trajectory_follower.hpp"

#include <algorithm>

#include "archi/trajectory/sample.hpp"

namespace archi {

TrajectoryFollower::TrajectoryFollower(SegmentWindow segments_in, int count_in, bool program_in,
                                       double feed_limit_in, double feed_in, bool streaming_in)
    : segments(segments_in),
      count(count_in),
      feed(feed_in),
      feed_target(feed_in),
      program(program_in),
      feed_limit(feed_limit_in),
      streaming(streaming_in) {
  for (int i = 1; i < count; ++i) checked_rest += segments[i].duration;
  find_block();
}

void TrajectoryFollower::find_block() {
  if (index >= count) return;
  const int line = segments[index].source_line;
  block_end = index + 1;
  block_rest = 0.0;
  while (block_end < count && segments[block_end].source_line == line)
    block_rest += segments[block_end++].duration;
}

Setpoint TrajectoryFollower::advance(double dt, double ramp_rate) {
  const double f0 = feed;
  const double ramp = dt * ramp_rate;
  feed = f0 + std::clamp(feed_target - f0, -ramp, ramp);
  const double feed_rate = (feed - f0) / dt;
  t += 0.5 * (f0 + feed) * dt;
  while (index < count && t >= segments[index].duration) {
    if (streaming && index + 1 == count) {
      // Starved, the last fraction of a tick's travel: held at the end of what was checked.
      t = segments[index].duration;
      feed = 0.0;
      break;
    }
    t -= segments[index].duration;
    ++index;
    if (index < count) checked_rest -= segments[index].duration;
    find_block();
  }
  if (done()) {  // at rest at the last segment's end
    const Segment& last = segments[count - 1];
    return Setpoint{sample(last, last.duration).pose, PoseRate::Zero(), PoseRate::Zero()};
  }
  // Trajectory time runs at the feed f: ẋ = f·x'(τ), ẍ = f²·x''(τ) + ḟ·x'(τ).
  Setpoint s = sample(segments[index], t);
  s.acceleration = s.acceleration * (feed * feed) + s.velocity * feed_rate;
  s.velocity *= feed;
  return s;
}

double TrajectoryFollower::starvation_ramp(double dt, double rate, bool& ran_dry) {
  ran_dry = false;
  if (!streaming || done()) return 0.0;
  const double f = feed;
  const double rest = to_checked_end();
  if (!starving) {
    // Judged for the next tick, with the feed still rising at the full rate (a resume just
    // before): where the ramp starts, f²/(2·rest) is then at most the rate, so it comes to rest
    // at the end of what was checked, never beyond it.
    const double next = f + rate * dt;
    if (rest > next * next / (2.0 * rate) + 2.0 * next * dt) return 0.0;
    starving = true;
    ran_dry = true;
  }
  feed_target = 0.0;
  return rest > 0.0 ? std::min(rate, f * f / (2.0 * rest)) : rate;
}

bool TrajectoryFollower::extend(int checked, double limit, bool more, double feed_override) {
  for (int i = count; i < checked; ++i) checked_rest += segments[i].duration;
  count = checked;
  streaming = more;
  // Lowered where the batch needs it: the feed ramps down before the batch, since the
  // trajectory was at least a stopping ramp away from the end of what was checked.
  feed_limit = std::min(feed_limit, limit);
  feed_target = std::min(feed_target, std::min(feed_override, feed_limit));
  const bool was_starving = starving;
  starving = false;
  find_block();
  return was_starving;
}

void TrajectoryFollower::resume(double to) {
  feed_target = to;
  if (block_stop) {
    block_stop = false;
    released_block_end = stop_at;
  }
}

PlanRequest TrajectoryFollower::rest_request(std::uint32_t sequence) const {
  PlanRequest r;
  r.sequence = sequence;
  r.kind = CommandKind::select_strategy;
  r.segments = segments;
  r.first = index;
  r.count = count - index;
  r.start_time = t;
  r.open_end = streaming;
  r.feed_limit = feed_limit;
  return r;
}

}  // namespace archi
