#include "archi/model/workspace.hpp"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "archi/model/kinematics.hpp"

namespace archi {
namespace {

constexpr WorkspaceViolation kOrder[] = {
    WorkspaceViolation::non_finite,       WorkspaceViolation::unreachable,
    WorkspaceViolation::arms_flat,        WorkspaceViolation::arms_vertical,
    WorkspaceViolation::drives_too_close, WorkspaceViolation::stroke,
};

const char* sub_robot_name(int s) { return s == 0 ? "A (drives 1, 2)" : "B (drives 3, 4)"; }

}  // namespace

WorkspaceViolation WorkspaceCheck::first() const {
  for (WorkspaceViolation v : kOrder)
    if (has(v)) return v;
  return WorkspaceViolation::none;
}

std::string WorkspaceCheck::describe() const {
  if (ok()) return "inside the workspace";
  std::ostringstream out;
  const char* sep = "";
  auto say = [&](WorkspaceViolation v, const std::string& text) {
    if (has(v)) out << sep << text, sep = "; ";
  };
  const std::string sub = sub_robot >= 0 ? sub_robot_name(sub_robot) : "";
  say(WorkspaceViolation::non_finite, "pose is not a finite number (NaN or infinite)");
  say(WorkspaceViolation::unreachable,
      "out of reach: the arms of sub-robot " + sub +
          " are too short for this depth; move up (y closer to 0)");
  say(WorkspaceViolation::arms_flat,
      "arms of sub-robot " + sub + " nearly flat (singular, no force along y); move down");
  say(WorkspaceViolation::arms_vertical,
      "arms of sub-robot " + sub + " nearly vertical (singular); move up");
  say(WorkspaceViolation::drives_too_close,
      "drives of sub-robot " + sub + " closer than their body length; move up");
  if (has(WorkspaceViolation::stroke)) {
    std::ostringstream s;
    s << "drive " << drive + 1 << " beyond its stroke (q" << drive + 1 << " = " << q(drive)
      << " m); move along x or turn the nacelle";
    say(WorkspaceViolation::stroke, s.str());
  }
  return out.str();
}

WorkspaceCheck check_workspace(const Machine& m, const Pose& x) {
  WorkspaceCheck check;
  auto flag = [&](WorkspaceViolation v, int sub_robot) {
    check.violations |= static_cast<std::uint32_t>(v);
    if (check.sub_robot < 0) check.sub_robot = sub_robot;
  };
  if (!x.allFinite()) {
    check.violations = static_cast<std::uint32_t>(WorkspaceViolation::non_finite);
    return check;
  }
  const Geometry& g = m.geometry;
  const Limits& lim = m.limits;
  const ArmJoints b = arm_joints(g, x);
  const Eigen::Vector2d joints[2] = {b.b12, b.b34};
  for (int s = 0; s < 2; ++s) {
    const double depth = -joints[s].y();  // rails at y = 0, nacelle below
    for (int i = 2 * s; i < 2 * s + 2; ++i) {
      const double l = g.arm_length[i];
      if (!(depth < l)) {
        flag(WorkspaceViolation::unreachable, s);
        continue;
      }
      const double angle = std::asin(depth / l);  // arm to the rails; negative above them
      if (angle < lim.min_arm_angle) flag(WorkspaceViolation::arms_flat, s);
      if (angle > lim.max_arm_angle) flag(WorkspaceViolation::arms_vertical, s);
    }
  }
  const auto q = inverse_kinematics(g, x);
  if (!q) return check;
  check.q = *q;
  for (int s = 0; s < 2; ++s)
    if (check.q(2 * s + 1) - check.q(2 * s) < lim.drive_body_length)
      flag(WorkspaceViolation::drives_too_close, s);
  for (int i = 0; i < kDrives; ++i) {
    if (check.q(i) < lim.stroke[i].min || check.q(i) > lim.stroke[i].max) {
      check.violations |= static_cast<std::uint32_t>(WorkspaceViolation::stroke);
      if (check.drive < 0) check.drive = i;
    }
  }
  return check;
}

std::optional<WorkspaceSlack> workspace_slack(const Machine& m, const Pose& x) {
  if (!x.allFinite()) return std::nullopt;
  const Geometry& g = m.geometry;
  const Limits& lim = m.limits;
  WorkspaceSlack slack;
  slack.arm_angle = std::numeric_limits<double>::infinity();
  const ArmJoints b = arm_joints(g, x);
  const Eigen::Vector2d joints[2] = {b.b12, b.b34};
  for (int s = 0; s < 2; ++s) {
    const double depth = -joints[s].y();  // as check_workspace: rails at y = 0
    for (int i = 2 * s; i < 2 * s + 2; ++i) {
      const double l = g.arm_length[i];
      if (!(depth < l)) return std::nullopt;
      const double angle = std::asin(depth / l);
      const double to_flat = angle - lim.min_arm_angle;
      const double to_vertical = lim.max_arm_angle - angle;
      const double least = std::min(to_flat, to_vertical);
      if (least < slack.arm_angle) {
        slack.arm_angle = least;
        slack.arm = i;
        slack.arm_flat = to_flat <= to_vertical;
      }
    }
  }
  const auto q = inverse_kinematics(g, x);
  if (!q) return std::nullopt;
  slack.spacing = std::numeric_limits<double>::infinity();
  for (int s = 0; s < 2; ++s) {
    const double spacing = (*q)(2 * s + 1) - (*q)(2 * s) - lim.drive_body_length;
    if (spacing < slack.spacing) {
      slack.spacing = spacing;
      slack.sub_robot = s;
    }
  }
  slack.stroke = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kDrives; ++i) {
    const double to_end = std::min((*q)(i)-lim.stroke[i].min, lim.stroke[i].max - (*q)(i));
    if (to_end < slack.stroke) {
      slack.stroke = to_end;
      slack.drive = i;
    }
  }
  return slack;
}

NearLimit near_limit(const WorkspaceSlack& slack, const WorkspaceMargin& margin) {
  NearLimit near = NearLimit::none;
  double used = 1.0;  // slack / margin of the nearest so far; within the margin below 1
  auto consider = [&](double s, double within, NearLimit limit) {
    if (within > 0.0 && s / within < used) {
      used = s / within;
      near = limit;
    }
  };
  consider(slack.stroke, margin.stroke, NearLimit::stroke);
  consider(slack.arm_angle, margin.arm_angle,
           slack.arm_flat ? NearLimit::arms_flat : NearLimit::arms_vertical);
  consider(slack.spacing, margin.spacing, NearLimit::drives_too_close);
  return near;
}

std::string describe_near(const WorkspaceSlack& slack, NearLimit limit, const Limits& limits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1);
  switch (limit) {
    case NearLimit::stroke:
      out << "drive " << slack.drive + 1 << " " << slack.stroke * 1e3
          << " mm from the end of its stroke";
      break;
    case NearLimit::arms_flat:
      out << "arms of sub-robot " << sub_robot_name(slack.arm / 2) << " "
          << degrees(slack.arm_angle) << "° from flat (" << degrees(limits.min_arm_angle) << "°)";
      break;
    case NearLimit::arms_vertical:
      out << "arms of sub-robot " << sub_robot_name(slack.arm / 2) << " "
          << degrees(slack.arm_angle) << "° from vertical (" << degrees(limits.max_arm_angle)
          << "°)";
      break;
    case NearLimit::drives_too_close:
      out << "drives of sub-robot " << sub_robot_name(slack.sub_robot) << " " << slack.spacing * 1e3
          << " mm from their body length";
      break;
    case NearLimit::none:
      break;
  }
  return out.str();
}

}  // namespace archi
