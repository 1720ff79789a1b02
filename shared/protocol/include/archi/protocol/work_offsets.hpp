#pragma once
// Work coordinate systems, as LinuxCNC: six work zeros G54..G59 and the G92 shift on top of
// the active one. A point a program names is the machine point
//   machine = program + system[active] + g92        (x, y in m and θ in rad, axis by axis)
// θ adds like x and y: the XY axes of a work system are never rotated. The core owns the
// table, keeps it across restarts (rtcore/core/work_offset_file.hpp) and publishes it in its
// status; the planners of the console and archi-ctl turn programs into machine moves with it.
#include <array>
#include <cstdint>
#include <string>

#include "archi/model/pose.hpp"
#include "archi/protocol/wire.hpp"

namespace archi {

inline constexpr int kWorkSystems = 6;  ///< G54..G59
/// The number a command gives the G92 shift (G54..G59 are 1..6).
inline constexpr std::int32_t kG92Shift = 0;
/// Largest offset accepted: what a program may name at most (parse_program.hpp's
/// kProgramValueLimit, 10⁶ mm and 10⁶°).
inline constexpr double kWorkOffsetLimit_m = 1000.0;
inline constexpr double kWorkOffsetLimit_rad = radians(1.0e6);

struct WorkOffsets {
  std::array<Vec3, kWorkSystems> system{};  ///< G54..G59: each work zero in machine coordinates
  Vec3 g92{};                               ///< the G92 shift, added to the active system
  std::int32_t active = 1;                  ///< 1..6: G54..G59
  std::uint32_t reserved = 0;

  /// What the active system adds to a program point (m, m, rad).
  Pose shift() const { return shift(active); }
  /// What system `s` (1..6) with the G92 shift adds to a program point.
  Pose shift(int s) const {
    return from_wire(system[static_cast<std::size_t>(s - 1)]) + from_wire(g92);
  }
  bool operator==(const WorkOffsets&) const = default;
};

/// true for 1..6 (G54..G59).
constexpr bool valid_work_system(int s) { return s >= 1 && s <= kWorkSystems; }

/// Touch off: the offset that makes the machine pose `here` the zero of `system` (1..6, with
/// the G92 shift in force) or, for kG92Shift, the G92 shift that makes it the zero of the
/// active system.
inline Pose touch_off(const WorkOffsets& t, int system, const Pose& here) {
  if (system == kG92Shift)
    return here - from_wire(t.system[static_cast<std::size_t>(t.active - 1)]);
  return here - from_wire(t.g92);
}

/// "G54".."G59" for 1..6, "G92" for kG92Shift, "?" otherwise.
inline std::string work_system_name(int s) {
  if (valid_work_system(s)) return "G5" + std::to_string(3 + s);
  return s == kG92Shift ? "G92" : "?";
}

}  // namespace archi
