#pragma once
// Is a pose one the machine may be at? docs/model.md "Singular or forbidden".
#include <cstdint>
#include <optional>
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

/// How far a reachable pose is from each limit check_workspace applies: the smallest slack of
/// each kind, negative beyond the limit (a slack below zero is exactly a refusal).
struct WorkspaceSlack {
  double stroke = 0.0;     ///< m: the drive nearest an end of its stroke
  int drive = -1;          ///< that drive (0..3)
  double arm_angle = 0.0;  ///< rad: the arm nearest the minimum or the maximum arm angle
  int arm = -1;            ///< that arm (0..3; arms 0, 1 are sub-robot A's)
  bool arm_flat = false;   ///< its nearest limit is the minimum angle (else the maximum)
  double spacing = 0.0;    ///< m: two drives of one sub-robot beyond their body length
  int sub_robot = -1;      ///< that sub-robot (0 = A, 1 = B)
};

/// The slacks of `x`; nothing for a pose that is not finite or that the arms cannot reach
/// (no arm angle, no drive position). Real-time safe.
std::optional<WorkspaceSlack> workspace_slack(const Machine& m, const Pose& x);

/// How near a limit a pose counts as near it, per kind ([workspace] near_stroke_mm,
/// near_arm_angle_deg, near_spacing_mm): the console marks the path within it.
struct WorkspaceMargin {
  double stroke = 0.02;             ///< m
  double arm_angle = radians(3.0);  ///< rad
  double spacing = 0.02;            ///< m
};

/// The limit a pose is near, by `margin`: of the slacks within their margin the one that has
/// used most of it (smallest slack / margin). What may be near, named as check_workspace names
/// a violation.
enum class NearLimit : std::uint8_t { none, stroke, arms_flat, arms_vertical, drives_too_close };
NearLimit near_limit(const WorkspaceSlack& slack, const WorkspaceMargin& margin);

/// "drive 2 12.3 mm from the end of its stroke", "arms of sub-robot A (drives 1, 2) 2.1° from
/// flat (15.0°)", "drives of sub-robot B (drives 3, 4) 8.0 mm from their body length": the near
/// limit and its slack, for an operator (allocates). Empty for NearLimit::none.
std::string describe_near(const WorkspaceSlack& slack, NearLimit limit, const Limits& limits);

}  // namespace archi
