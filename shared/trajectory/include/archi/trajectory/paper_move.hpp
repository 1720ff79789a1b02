#pragma once
// The paper's experiment (Marquet et al. 2002, section IV.3): the nacelle from
// (0.95 m, −0.5 m, 90°) to (1.35 m, −0.65 m, 0°) in 400 ms on the sine/ramp profile. archi-sim,
// the console's "Paper's move", the core's default start pose and the tests all run this one.
#include "archi/model/pose.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi {

inline const Pose kPaperMoveStart{0.95, -0.5, radians(90.0)};
inline const Pose kPaperMoveEnd{1.35, -0.65, 0.0};
inline constexpr double kPaperMoveDuration = 0.4;  ///< s
inline constexpr Profile kPaperMoveProfile = Profile::sine_ramp;

}  // namespace archi
