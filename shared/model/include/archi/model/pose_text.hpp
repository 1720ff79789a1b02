#pragma once
// A pose as people type it on a command line: "x,y,θ" in metres, metres and degrees, e.g.
// "0.95,-0.5,90". One reading for archi-rtcore, archi-ctl and archi-sim.
#include <string_view>

#include "archi/model/pose.hpp"

namespace archi {

/// The pose `text` names (θ converted to radians, not wrapped). Throws std::invalid_argument
/// naming `option` and what is wrong (not three numbers, a number that is not one or not
/// finite), with an example of what is expected.
Pose parse_pose_text(std::string_view text, std::string_view option);

}  // namespace archi
