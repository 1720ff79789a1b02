#pragma once
// The conversions of the Comedi backend, as free functions so that the simulated board uses
// their inverses and the unit tests check both directions. All real-time (no allocation).
//
//   force command:  F (N) → clamp ±limit → V = polarity · F / k + offset → clamp to the DAC
//                   range → code = round((V − v_min) / (v_max − v_min) · maxdata)
//   encoder:        count (two's complement of the counter's 32 bits) →
//                   q = offset + polarity · metres_per_count · count
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace archi {

struct ForceScale {
  double newtons_per_volt = 75.0;  ///< the amplifier's force constant k
  int polarity = 1;                ///< +1 or −1
  double offset_volts = 0.0;
  double limit_newtons = 750.0;  ///< clamp before converting
  double volts_min = -10.0;      ///< the DAC range (from the board)
  double volts_max = 10.0;
  std::uint32_t maxdata = 65535;  ///< the DAC's largest code (from the board)
};

/// Volts for a force, clamped first to ±limit, then to the DAC range. Real-time.
inline double volts_for_force(double force, const ForceScale& s) noexcept {
  const double f = std::clamp(force, -s.limit_newtons, s.limit_newtons);
  const double v = s.polarity * f / s.newtons_per_volt + s.offset_volts;
  return std::clamp(v, s.volts_min, s.volts_max);
}

/// The DAC code nearest to `volts` (clamped to the range). Real-time.
inline std::uint32_t dac_code(double volts, const ForceScale& s) noexcept {
  const double span = s.volts_max - s.volts_min;
  const double x = (std::clamp(volts, s.volts_min, s.volts_max) - s.volts_min) / span;
  return static_cast<std::uint32_t>(std::lround(x * static_cast<double>(s.maxdata)));
}

/// The inverse, as the amplifier sees it: code → volts. Real-time.
inline double volts_of_code(std::uint32_t code, const ForceScale& s) noexcept {
  return s.volts_min +
         (s.volts_max - s.volts_min) * static_cast<double>(code) / static_cast<double>(s.maxdata);
}

/// The force an amplifier with this force constant, polarity and zero makes of `volts`.
inline double force_for_volts(double volts, const ForceScale& s) noexcept {
  return s.polarity * (volts - s.offset_volts) * s.newtons_per_volt;
}

struct EncoderScale {
  double metres_per_count = 1.0e-6;
  int polarity = 1;
  double offset_metres = 0.0;  ///< q at count 0
};

/// A counter reading as a signed count: the 32-bit counter wraps, its two's complement does not
/// (up to ±2³¹ counts, 2147 m at 1 µm). Real-time.
inline std::int32_t signed_count(std::uint32_t raw) noexcept {
  return static_cast<std::int32_t>(raw);  // C++20 semantics; two's complement on every target
}

/// q (m) for a counter reading. Real-time.
inline double position_of_count(std::uint32_t raw, const EncoderScale& s) noexcept {
  return s.offset_metres + s.polarity * s.metres_per_count * static_cast<double>(signed_count(raw));
}

/// The counter reading of position q (the simulated board's encoder). Real-time.
inline std::uint32_t count_of_position(double q, const EncoderScale& s) noexcept {
  const auto c = static_cast<std::int64_t>(
      std::llround(s.polarity * (q - s.offset_metres) / s.metres_per_count));
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(c) & 0xffffffffu);
}

}  // namespace archi
