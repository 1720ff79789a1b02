#pragma once
// Is a pose one the machine may be at? docs/model.md "Singular or forbidden".
#include <cstdint>
#include <string>

#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"

namespace archi {

/// Every reason a pose can be refused; a check reports all that apply.
enum class WorkspaceViolation : std::uint32_t {
  none = 0,
  non_finite = 1u << 0,        ///< x, y or θ is NaN or infinite
  unreachable = 1u << 1,       ///< an arm is shorter than the joint's depth
  stroke = 1u << 2,            ///< a drive beyond its stroke (see `drive`)
  arms_flat = 1u << 3,         ///< a sub-robot's arms below the minimum angle: no y force
  arms_vertical = 1u << 4,     ///< a sub-robot's arms above the maximum angle
  drives_too_close = 1u << 5,  ///< two drives of one sub-robot nearer than their body length
};

struct WorkspaceCheck {
  std::uint32_t violations = 0;  ///< OR of WorkspaceViolation bits
  int drive = -1;                ///< first drive (0..3) beyond its stroke, −1 if none
  int sub_robot = -1;  ///< first sub-robot (0 = A: drives 1, 2; 1 = B: drives 3, 4) at fault
  DrivePositions q = DrivePositions::Zero();  ///< inverse model, where reachable

  bool ok() const { return violations == 0; }
  bool has(WorkspaceViolation v) const { return (violations & static_cast<std::uint32_t>(v)) != 0; }
  /// The most fundamental violation, for a reason code.
  WorkspaceViolation first() const;
  /// What is wrong, in words for an operator (allocates: not for the real-time path).
  std::string describe() const;
};

/// Checks a pose against strokes, singularity margins and drive spacing. Real-time safe.
WorkspaceCheck check_workspace(const Machine& m, const Pose& x);

}  // namespace archi
