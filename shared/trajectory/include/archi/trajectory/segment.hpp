#pragma once
// A motion is a chain of segments. With the sine-ramp and quintic laws each segment starts and
// ends at rest (exact stop); with the path law a segment starts and ends at the speeds and
// accelerations its `law` gives, so that a chain of them is a continuous path (G64, the
// program planner's continuous_path.hpp). A segment is a plain value (no heap), so the
// real-time core can hold a program in a fixed array.
#include <cstdint>
#include <span>

#include "archi/model/pose.hpp"

namespace archi {

/// Desired motion at one instant.
struct Setpoint {
  Pose pose = Pose::Zero();
  PoseRate velocity = PoseRate::Zero();
  PoseRate acceleration = PoseRate::Zero();
};

/// Time law s(t) from 0 to 1 along a segment.
enum class Profile : std::uint8_t {
  sine_ramp = 0,  ///< the paper's: velocity ramp with sinusoidal blends over the first and
                  ///< last third (V = 1/(1 − a), a = 1/3), docs/model.md
  quintic = 1,    ///< fifth-order polynomial, zero velocity and acceleration at both ends
  path = 2,       ///< fifth-order polynomial with the rates of `Segment::law` at both ends
};

/// The ends of the path law (Profile::path), in the segment's normalised time τ = t / T and
/// normalised position s ∈ [0, 1]: ds/dτ and d²s/dτ² at τ = 0 and at τ = 1. s(τ) is the
/// quintic Hermite polynomial through s(0) = 0 and s(1) = 1 with these derivatives; all zero
/// is the quintic law. In physical units: speed along the path v = L · (ds/dτ) / T and
/// acceleration a = L · (d²s/dτ²) / T², L the segment's length.
struct PathLaw {
  double rate_in = 0.0, acceleration_in = 0.0;    ///< ds/dτ, d²s/dτ² at τ = 0
  double rate_out = 0.0, acceleration_out = 0.0;  ///< ds/dτ, d²s/dτ² at τ = 1
};

/// θ along a segment as a function of its path parameter s ∈ [0, 1]: the cubic Hermite
/// polynomial through θ(0) = θ₀ and θ(1) = θ₁ whose slopes dθ/ds at the ends are
/// (θ₁ − θ₀) + `bend_in` and (θ₁ − θ₀) + `bend_out`. No bend (the default) is θ linear in s,
/// θ = θ₀ + s (θ₁ − θ₀), θ turning with the path at a constant dθ/ds; bends let θ's rate
/// change along the segment, as a continuous path's corner blend needs to carry θ from one
/// move's rate to the next one's. In the Hermite basis,
///   θ(s) = θ₀ + s (θ₁ − θ₀) + bend_in · s (1 − s)² − bend_out · s² (1 − s).
struct ThetaLaw {
  double bend_in = 0.0;   ///< rad: dθ/ds at s = 0 less θ₁ − θ₀
  double bend_out = 0.0;  ///< rad: dθ/ds at s = 1 less θ₁ − θ₀
};

enum class SegmentKind : std::uint8_t {
  line = 0,  ///< straight in x, y (also a point-to-point move: G0, G1)
  arc = 1,   ///< circular arc in x, y about `center` (G2 clockwise, G3 counter-clockwise)
};

/// The spindle as a program commands it (M3 S…, M5). ARCHI's spindle output is one on/off line
/// (MachineConfig hardware.outputs.spindle), so it turns one way only.
enum class Spindle : std::uint8_t {
  off = 0,        ///< M5, or no M3 yet
  clockwise = 1,  ///< M3
};

/// One segment: x, y along a line or arc, θ from start to end along `theta` (linear unless
/// bent), all with the same time law.
struct Segment {
  SegmentKind kind = SegmentKind::line;
  Profile profile = Profile::sine_ramp;
  Pose start = Pose::Zero();
  Pose end = Pose::Zero();
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< arc only
  std::int8_t direction = 1;       ///< arc only: +1 counter-clockwise, −1 clockwise
  double duration = 0.0;           ///< s, > 0
  std::int32_t source_line = -1;   ///< program line it came from, −1 for none
  PathLaw law;                     ///< Profile::path only
  ThetaLaw theta;                  ///< θ(s); linear by default
  Spindle spindle = Spindle::off;  ///< in force over the segment: the core sets it at its start
  double spindle_rpm = 0.0;        ///< S in force (rpm), recorded (the output is on or off)
};

/// s: how long a chain of segments runs, its durations added up.
inline double motion_duration(std::span<const Segment> motion) {
  double t = 0.0;
  for (const Segment& s : motion) t += s.duration;
  return t;
}

}  // namespace archi
