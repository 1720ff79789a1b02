#include "degraded_stop.hpp"

#include <algorithm>
#include <cmath>

#include "archi/model/dynamics.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/model/three_drive_statics.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

constexpr int kTrajectorySamples = 48;   ///< along a trajectory's stop, its ends included
constexpr int kJogSampleEvery = 8;       ///< ticks between two samples of a jog's stop
constexpr double kLongestJogStop = 2.0;  ///< s: a jog at rest later is not checked further

/// One sample of the stop: the pose's conditioning and the three drives' forces there.
void check(const Machine& machine, int failed, double min_conditioning, const Setpoint& s,
           ThreeDriveStop& out) {
  const auto jm = jacobian(machine.geometry, s.pose);
  if (!jm) {
    out.feasible = false;
    out.min_conditioning = 0.0;
    return;
  }
  const double c = three_drive_conditioning(*jm, failed);
  out.min_conditioning = std::min(out.min_conditioning, c);
  if (c < min_conditioning) out.feasible = false;
  const auto wrench = inverse_dynamics(machine, s.pose, s.velocity, s.acceleration);
  const DriveForces fr = friction(machine.inertia, DriveVelocities(*jm * s.velocity));
  const auto forces = wrench ? three_drive_forces(*jm, failed, *wrench, fr) : std::nullopt;
  if (!forces) {
    out.feasible = false;
    return;
  }
  out.peak_force = std::max(out.peak_force, forces->cwiseAbs().maxCoeff());
  if (out.peak_force > machine.limits.drive_force) out.feasible = false;
}

}  // namespace

ThreeDriveStop check_trajectory_stop(const Machine& machine, int failed, double min_conditioning,
                                     SegmentWindow segments, int count, int index, double t,
                                     double feed, double rate, bool open_end) {
  ThreeDriveStop out;
  if (!(rate > 0.0) || index >= count) return out;
  out.duration = std::max(feed, 0.0) / rate;
  // Trajectory time after u seconds of the ramp: τ = t + f u − r u²/2; one segment walk.
  int i = index;
  double start = 0.0;  // trajectory time of segments[i]'s start, from the current segment's
  for (int n = 0; n < kTrajectorySamples; ++n) {
    const double u = out.duration * n / (kTrajectorySamples - 1);
    const double f = std::max(feed - rate * u, 0.0);
    const double tau = t + feed * u - 0.5 * rate * u * u;
    while (i < count && tau - start >= segments[i].duration) start += segments[i++].duration;
    if (i >= count && open_end) {
      out.feasible = false;
      out.past_checked_end = true;
      break;
    }
    if (i >= count) {  // the motion ends first, at rest at its end
      const Segment& last = segments[count - 1];
      check(machine, failed, min_conditioning,
            Setpoint{sample(last, last.duration).pose, PoseRate::Zero(), PoseRate::Zero()}, out);
      break;
    }
    Setpoint s = sample(segments[i], tau - start);
    // ẋ = f x'(τ), ẍ = f² x''(τ) + ḟ x'(τ), ḟ = −r while the feed ramps.
    s.acceleration = s.acceleration * (f * f) - s.velocity * (f > 0.0 ? rate : 0.0);
    s.velocity *= f;
    check(machine, failed, min_conditioning, s, out);
  }
  return out;
}

ThreeDriveStop check_jog_stop(const Machine& machine, int failed, double min_conditioning, Jog jog,
                              double dt) {
  ThreeDriveStop out;
  jog.stop();
  check(machine, failed, min_conditioning, jog.setpoint(), out);
  const int ticks = static_cast<int>(kLongestJogStop / dt);
  for (int n = 1; n <= ticks && !jog.at_rest(); ++n) {
    const Setpoint& s = jog.step(dt);
    out.duration = n * dt;
    if (n % kJogSampleEvery == 0 || jog.at_rest()) check(machine, failed, min_conditioning, s, out);
  }
  if (!jog.at_rest()) out.feasible = false;
  return out;
}

}  // namespace archi
