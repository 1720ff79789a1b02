#include "command_check.hpp"

#include <cmath>

#include "archi/config/control_settings.hpp"
#include "archi/model/workspace.hpp"

namespace archi {

namespace {

bool finite(const Vec3& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

/// The laws a move may ask for; a program segment may also have the path law.
bool known(Profile p) { return p == Profile::sine_ramp || p == Profile::quintic; }
bool known_in_program(Profile p) { return known(p) || p == Profile::path; }
bool known(Strategy s) {
  return s == Strategy::two_arm || s == Strategy::min_euclidean || s == Strategy::min_infinity;
}
bool known(CommandKind k) {
  const auto v = static_cast<std::uint16_t>(k);
  return v >= static_cast<std::uint16_t>(CommandKind::enable) &&
         v <= static_cast<std::uint16_t>(CommandKind::single_block);
}

constexpr double kMaxGainKp = 1.0e7;  ///< N/m (or N·m/rad): far above any stable tuning
constexpr double kMaxGainKd = 1.0e5;  ///< N·s/m

using Text = MessageText;

RejectReason bad(Text& why, RejectReason r, std::string_view what) {
  why << what;
  return r;
}

RejectReason check_segment(const WireSegment& s, const CoreSettings& settings, Text& why) {
  if (!finite(s.start) || !finite(s.end) || !std::isfinite(s.center[0]) ||
      !std::isfinite(s.center[1]) || !std::isfinite(s.duration)) {
    return bad(why, RejectReason::not_finite,
               "segment has a NaN or infinite coordinate or duration");
  }
  if (s.kind != SegmentKind::line && s.kind != SegmentKind::arc) {
    return bad(why, RejectReason::unknown_value, "segment kind is neither line (0) nor arc (1)");
  }
  if (!known_in_program(s.profile)) {
    return bad(why, RejectReason::unknown_value,
               "segment profile is neither sine-ramp (0), quintic (1) nor path (2)");
  }
  for (const double v : s.law) {
    if (!std::isfinite(v))
      return bad(why, RejectReason::not_finite, "segment path law has a NaN or infinite rate");
    if (v != 0.0 && s.profile != Profile::path) {
      return bad(why, RejectReason::unknown_value,
                 "segment has path-law rates but not the path profile (2): set one or zero the "
                 "other");
    }
  }
  if (!std::isfinite(s.theta[0]) || !std::isfinite(s.theta[1]))
    return bad(why, RejectReason::not_finite, "segment θ law has a NaN or infinite bend");
  if (s.spindle != Spindle::off && s.spindle != Spindle::clockwise) {
    return bad(why, RejectReason::unknown_value, "segment spindle is neither off (0) nor M3 (1)");
  }
  if (!std::isfinite(s.spindle_rpm)) {
    return bad(why, RejectReason::not_finite, "segment spindle speed is NaN or infinite");
  }
  if (s.spindle_rpm < 0.0 || s.spindle_rpm > 1.0e6) {
    return bad(why, RejectReason::out_of_range, "segment spindle speed must be in [0, 1e6] rpm");
  }
  if (s.kind == SegmentKind::arc && s.direction != 1 && s.direction != -1) {
    return bad(why, RejectReason::unknown_value, "arc direction must be +1 (G3) or -1 (G2)");
  }
  if (!(s.duration > 0.0) || s.duration > settings.max_duration) {
    why << "segment duration "
        << "must be in (0, ";
    why.fixed(settings.max_duration, 0) << "] s";
    return RejectReason::out_of_range;
  }
  return RejectReason::none;
}

}  // namespace

void describe_violation(const WorkspaceCheck& check, Text& why) {
  switch (check.first()) {
    case WorkspaceViolation::none:
      why << "inside the workspace";
      break;
    case WorkspaceViolation::non_finite:
      why << "not a number";
      break;
    case WorkspaceViolation::unreachable:
      why << "out of the arms' reach";
      break;
    case WorkspaceViolation::stroke:
      why << "drive " << (check.drive + 1) << " beyond its stroke";
      break;
    case WorkspaceViolation::arms_flat:
      why << "arms of sub-robot " << (check.sub_robot == 0 ? "A" : "B") << " too flat (singular)";
      break;
    case WorkspaceViolation::arms_vertical:
      why << "arms of sub-robot " << (check.sub_robot == 0 ? "A" : "B") << " too steep (singular)";
      break;
    case WorkspaceViolation::drives_too_close:
      why << "drives of sub-robot " << (check.sub_robot == 0 ? "A" : "B")
          << " closer than their bodies";
      break;
  }
}

RejectReason check_fields(const Command& c, const Machine& machine, const CoreSettings& settings,
                          Text& why) {
  if (!known(c.kind)) {
    why << "command kind " << static_cast<std::uint32_t>(c.kind)
        << " is not one this core knows (protocol version mismatch?)";
    return RejectReason::unknown_command;
  }
  switch (c.kind) {
    case CommandKind::move: {
      if (!finite(c.pose) || !std::isfinite(c.duration)) {
        return bad(why, RejectReason::not_finite, "move target or duration is NaN or infinite");
      }
      if (!known(c.profile)) {
        return bad(why, RejectReason::unknown_value,
                   "move profile is neither sine-ramp (0) nor quintic (1)");
      }
      if (c.duration < settings.min_move_duration || c.duration > settings.max_duration) {
        why << "move duration ";
        why.fixed(c.duration, 3) << " s outside [";
        why.fixed(settings.min_move_duration, 2) << ", ";
        why.fixed(settings.max_duration, 0) << "] s";
        return RejectReason::out_of_range;
      }
      const WorkspaceCheck target = check_workspace(machine, from_wire(c.pose));
      if (!target.ok()) {
        why << "move target outside the workspace: ";
        describe_violation(target, why);
        return RejectReason::workspace;
      }
      return RejectReason::none;
    }
    case CommandKind::jog: {
      if (!finite(c.velocity) || !std::isfinite(c.lease)) {
        return bad(why, RejectReason::not_finite, "jog velocity or lease is NaN or infinite");
      }
      if (!(c.lease > 0.0) || c.lease > kMaxJogLease) {
        why << "jog lease must be in (0, ";
        why.fixed(kMaxJogLease, 2) << "] s";
        return RejectReason::out_of_range;
      }
      const char* axis[] = {"x", "y", "theta"};
      for (int i = 0; i < 3; ++i) {
        const double limit = settings.jog.max_velocity[i];
        if (std::abs(c.velocity[static_cast<std::size_t>(i)]) > limit * (1.0 + 1e-9)) {
          why << "jog speed on " << axis[i] << " above the jog limit of ";
          if (i < 2)
            why.fixed(limit, 3) << " m/s";
          else
            why.fixed(degrees(limit), 1) << " deg/s";
          return RejectReason::out_of_range;
        }
      }
      return RejectReason::none;
    }
    case CommandKind::program_segment:
      return check_segment(c.segment, settings, why);
    case CommandKind::program_commit:
      if (c.value != 0.0 && c.value != 1.0)
        return bad(why, RejectReason::out_of_range,
                   "program commit's value is 1 (more segments follow) or 0 (the program's end)");
      return RejectReason::none;
    case CommandKind::feed_override:
      if (!std::isfinite(c.value))
        return bad(why, RejectReason::not_finite, "feed override is NaN or infinite");
      if (c.value < 0.0 || c.value > kMaxFeedOverride) {
        why << "feed override must be in [0, ";
        why.fixed(kMaxFeedOverride, 2) << "]";
        return RejectReason::out_of_range;
      }
      return RejectReason::none;
    case CommandKind::select_strategy: {
      if (!known(c.strategy)) {
        return bad(why, RejectReason::unknown_value,
                   "strategy must be two-arm (0), euclidean (1) or infinity (2)");
      }
      if (!std::isfinite(c.value))
        return bad(why, RejectReason::not_finite, "preload is NaN or infinite");
      const double max_preload = 0.5 * machine.limits.drive_force;
      if (std::abs(c.value) > max_preload) {
        why << "preload must be within +-";
        why.fixed(max_preload, 0) << " N (half the drive force limit)";
        return RejectReason::out_of_range;
      }
      return RejectReason::none;
    }
    case CommandKind::set_work_offset:
      if (!valid_work_system(c.work_system) && c.work_system != kG92Shift)
        return bad(why, RejectReason::unknown_value,
                   "work system must be 1..6 (G54..G59) or 0 (the G92 shift)");
      if (!finite(c.work_offset))
        return bad(why, RejectReason::not_finite, "work offset is NaN or infinite");
      if (std::abs(c.work_offset[0]) > kWorkOffsetLimit_m ||
          std::abs(c.work_offset[1]) > kWorkOffsetLimit_m ||
          std::abs(c.work_offset[2]) > kWorkOffsetLimit_rad) {
        return bad(why, RejectReason::out_of_range,
                   "work offset beyond +-1000 m on x or y or +-1e6 deg on theta (what a program "
                   "may name)");
      }
      return RejectReason::none;
    case CommandKind::single_block:
      if (c.value != 0.0 && c.value != 1.0)
        return bad(why, RejectReason::out_of_range, "single block is 1 (on) or 0 (off)");
      return RejectReason::none;
    case CommandKind::select_work_offset:
      if (!valid_work_system(c.work_system))
        return bad(why, RejectReason::unknown_value,
                   "work system to select must be 1..6 (G54..G59); G92 adds to the active one");
      return RejectReason::none;
    case CommandKind::set_gains:
      if (!finite(c.kp) || !finite(c.kd))
        return bad(why, RejectReason::not_finite, "a gain is NaN or infinite");
      for (std::size_t i = 0; i < 3; ++i) {
        if (!(c.kp[i] > 0.0) || c.kp[i] > kMaxGainKp) {
          return bad(why, RejectReason::out_of_range, "kp must be in (0, 1e7] on every axis");
        }
        if (c.kd[i] < 0.0 || c.kd[i] > kMaxGainKd) {
          return bad(why, RejectReason::out_of_range, "kd must be in [0, 1e5] on every axis");
        }
      }
      return RejectReason::none;
    default:
      return RejectReason::none;
  }
}

void pose_text(MessageText& t, const Pose& x) {
  t << "(";
  t.fixed(x.x() * 1000.0, 1) << " mm, ";
  t.fixed(x.y() * 1000.0, 1) << " mm, ";
  t.fixed(degrees(x.z()), 2) << " deg)";
}

}  // namespace archi
