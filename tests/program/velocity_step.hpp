#pragma once
// A bound on how much the setpoint's velocity may change in one tick while the core follows a
// chain of segments: the largest change the chain itself makes at its programmed feed, sampled
// every `dt` independently of the core, plus what the steepest feed ramp the plan check covers
// adds to it (ḟ·|x'| ≤ rate·v_max). A hold, a resume or a stream that ran dry must stay within
// it: a velocity step is a force impulse.
#include <algorithm>
#include <span>

#include "archi/trajectory/sample.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi::test {

inline double velocity_step_bound(std::span<const Segment> program, double dt, double ramp_rate) {
  double largest = 0.0, fastest = 0.0;
  PoseRate before = PoseRate::Zero();
  for (const Segment& s : program)
    for (double t = 0.0; t < s.duration; t += dt) {
      const PoseRate v = sample(s, t).velocity;
      largest = std::max(largest, (v - before).head<2>().norm());
      fastest = std::max(fastest, v.head<2>().norm());
      before = v;
    }
  return 1.05 * largest + ramp_rate * fastest * dt;
}

}  // namespace archi::test
