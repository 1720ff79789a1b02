#pragma once
// Time laws s(τ) from 0 to 1 over the normalised time τ = t / T ∈ [0, 1] (segment.hpp).
#include "archi/trajectory/segment.hpp"

namespace archi {

/// s and its derivatives with respect to τ (multiply by 1/T and 1/T² for time).
struct ProfilePoint {
  double s = 0.0;    ///< position along the segment, 0..1
  double ds = 0.0;   ///< ds/dτ
  double dds = 0.0;  ///< d²s/dτ²
};

/// The law at τ, clamped to [0, 1]. sine_ramp (docs/model.md, a = 1/3, V = 1/(1 − a)):
///   ds/dτ = V (1 − cos(πτ/a)) / 2 for τ < a, V in the middle, mirrored over the last third;
/// quintic: s = 10τ³ − 15τ⁴ + 6τ⁵; path: the quintic Hermite polynomial of `law`
/// (segment.hpp), the quintic's when `law` is all zero. Real-time.
ProfilePoint evaluate(Profile profile, double tau, const PathLaw& law = {});

/// max over τ of ds/dτ: 1.5 for sine_ramp, 1.875 for quintic (and path with a zero law).
double peak_rate(Profile profile);

/// max over τ of |d²s/dτ²|: V π / (2a) ≈ 7.07 for sine_ramp, 10/√3 ≈ 5.77 for quintic.
double peak_acceleration(Profile profile);

}  // namespace archi
