#include "archi/trajectory/profile.hpp"

#include <algorithm>
#include <cmath>

#include "archi/model/pose.hpp"

namespace archi {
namespace {

constexpr double kBlend = 1.0 / 3.0;              // a: each blend lasts a third of the time
constexpr double kCruise = 1.0 / (1.0 - kBlend);  // V, so that the area under ds/dτ is 1

// The acceleration blend from rest: 0 ≤ τ ≤ a.
ProfilePoint blend_in(double tau) {
  const double w = kPi / kBlend;
  return {0.5 * kCruise * (tau - std::sin(w * tau) / w), 0.5 * kCruise * (1.0 - std::cos(w * tau)),
          0.5 * kCruise * w * std::sin(w * tau)};
}

ProfilePoint sine_ramp(double tau) {
  if (tau <= kBlend) return blend_in(tau);
  if (tau < 1.0 - kBlend) return {0.5 * kCruise * kBlend + kCruise * (tau - kBlend), kCruise, 0.0};
  const ProfilePoint mirror = blend_in(1.0 - tau);  // the deceleration is the blend run backwards
  return {1.0 - mirror.s, mirror.ds, -mirror.dds};
}

ProfilePoint quintic(double tau) {
  const double t2 = tau * tau, t3 = t2 * tau;
  return {t3 * (10.0 - 15.0 * tau + 6.0 * t2), 30.0 * t2 * (1.0 - 2.0 * tau + t2),
          60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2)};
}

}  // namespace

ProfilePoint evaluate(Profile profile, double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return profile == Profile::quintic ? quintic(tau) : sine_ramp(tau);
}

double peak_rate(Profile profile) { return profile == Profile::quintic ? 1.875 : kCruise; }

double peak_acceleration(Profile profile) {
  return profile == Profile::quintic ? 10.0 / std::sqrt(3.0) : 0.5 * kCruise * kPi / kBlend;
}

}  // namespace archi
