#pragma once
// The setpoint of a segment at a time: what the control loop asks for each tick.
#include "archi/trajectory/segment.hpp"

namespace archi {

/// Pose, velocity and acceleration of `segment` at `t` seconds from its start, t clamped to
/// [0, duration] (at rest before and after). Lines move C along the straight line, arcs move
/// the angle about the centre (and the radius, if the ends' radii differ a little) with the
/// same law; θ follows its law in s (ThetaLaw: linear unless bent), so θ̇ = θ′(s) ṡ and
/// θ̈ = θ″(s) ṡ² + θ′(s) s̈. Real-time.
Setpoint sample(const Segment& segment, double t);

/// The pose at the fraction `s` ∈ [0, 1] of `segment`'s path (its time law aside): the point
/// sample() puts C at where the law reaches s, θ(s) of its law. Real-time.
Pose pose_along(const Segment& segment, double s);

/// The pose at the fraction `s` of `segment`'s path and its derivatives with respect to s:
/// ẋ = x′ ṡ and ẍ = x′ s̈ + x″ ṡ² along the path, whatever the time law. Real-time.
struct PathDerivatives {
  Pose pose = Pose::Zero();
  PoseRate first = PoseRate::Zero();   ///< x′ = dx/ds
  PoseRate second = PoseRate::Zero();  ///< x″ = d²x/ds²
};
PathDerivatives derivatives_along(const Segment& segment, double s);

}  // namespace archi
