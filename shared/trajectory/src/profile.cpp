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

// The quintic Hermite polynomial with s(0) = 0, s(1) = 1 and the law's derivatives at the
// ends: s = H₅ + d₀ H₁ + e₀ H₂ + d₁ H₄ + e₁ H₃ with
//   H₁ = τ − 6τ³ + 8τ⁴ − 3τ⁵,  H₂ = (τ² − 3τ³ + 3τ⁴ − τ⁵) / 2,  H₃ = (τ³ − 2τ⁴ + τ⁵) / 2,
//   H₄ = −4τ³ + 7τ⁴ − 3τ⁵,    H₅ = 10τ³ − 15τ⁴ + 6τ⁵,
// written as s = Σ c_k τ^k.
ProfilePoint hermite(const PathLaw& law, double tau) {
  const double d0 = law.rate_in, e0 = law.acceleration_in;
  const double d1 = law.rate_out, e1 = law.acceleration_out;
  const double c1 = d0, c2 = 0.5 * e0;
  const double c3 = 10.0 - 6.0 * d0 - 1.5 * e0 + 0.5 * e1 - 4.0 * d1;
  const double c4 = -15.0 + 8.0 * d0 + 1.5 * e0 - e1 + 7.0 * d1;
  const double c5 = 6.0 - 3.0 * d0 - 0.5 * e0 + 0.5 * e1 - 3.0 * d1;
  const double t = tau;
  return {t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * c5)))),
          c1 + t * (2.0 * c2 + t * (3.0 * c3 + t * (4.0 * c4 + t * 5.0 * c5))),
          2.0 * c2 + t * (6.0 * c3 + t * (12.0 * c4 + t * 20.0 * c5))};
}

}  // namespace

ProfilePoint evaluate(Profile profile, double tau, const PathLaw& law) {
  tau = std::clamp(tau, 0.0, 1.0);
  switch (profile) {
    case Profile::quintic:
      return quintic(tau);
    case Profile::path:
      return hermite(law, tau);
    case Profile::sine_ramp:
      break;
  }
  return sine_ramp(tau);
}

double peak_rate(Profile profile) { return profile == Profile::sine_ramp ? kCruise : 1.875; }

double peak_acceleration(Profile profile) {
  return profile == Profile::sine_ramp ? 0.5 * kCruise * kPi / kBlend : 10.0 / std::sqrt(3.0);
}

}  // namespace archi
