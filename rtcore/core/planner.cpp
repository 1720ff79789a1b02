#include "planner.hpp"

#include <cstdio>
#include <span>
#include <string>

#include "archi/motion/plan_check.hpp"
#include "archi/trajectory/path.hpp"

namespace archi {

namespace {

RejectReason reason_of(PlanRefusal refusal, CommandKind kind) {
  switch (refusal) {
    case PlanRefusal::none: return RejectReason::none;
    case PlanRefusal::invalid_segment:
      return kind == CommandKind::move ? RejectReason::out_of_range : RejectReason::program_invalid;
    case PlanRefusal::discontinuous: return RejectReason::program_invalid;
    case PlanRefusal::workspace: return RejectReason::workspace;
    case PlanRefusal::drive_speed: return RejectReason::drive_speed;
    case PlanRefusal::drive_force: return RejectReason::drive_force;
  }
  return RejectReason::program_invalid;
}

}  // namespace

PlanResult Planner::check(const PlanRequest& r) const {
  PlanResult out;
  out.sequence = r.sequence;
  out.kind = r.kind;
  PlanVerdict verdict;
  std::string summary;
  try {
    if (r.kind == CommandKind::move) {
      const Segment segment =
          line_segment(from_wire(r.from), from_wire(r.to), r.duration, r.profile);
      out.segment = to_wire(segment);
      verdict = check_plan(machine_, r.control, segment);
      summary = "move to " + describe_pose(segment.end);
    } else {
      if (r.count <= 0) {
        out.reason = RejectReason::program_invalid;
        copy_text(out.text, "the program is empty: send its segments before program_commit");
        return out;
      }
      verdict = check_plan(machine_, r.control,
                           std::span<const Segment>(r.chain, static_cast<std::size_t>(r.count)));
      summary = "program of " + std::to_string(r.count) + " segments checked";
    }
  } catch (const PathError& e) {
    out.reason = r.kind == CommandKind::move ? RejectReason::out_of_range : RejectReason::program_invalid;
    copy_text(out.text, e.what());
    return out;
  }
  out.peak_drive_speed = verdict.peak_drive_speed;
  out.peak_drive_force = verdict.peak_drive_force;
  if (!verdict.ok) {
    out.reason = reason_of(verdict.code, r.kind);
    copy_text(out.text, verdict.reason);
    return out;
  }
  out.ok = true;
  char peaks[64];
  std::snprintf(peaks, sizeof peaks, "; peak drive speed %.2f m/s, force %.0f N",
                verdict.peak_drive_speed, verdict.peak_drive_force);
  copy_text(out.text, summary + peaks);
  return out;
}

bool Planner::serve_once() {
  const std::optional<PlanRequest> r = requests_.pop();
  if (!r) return false;
  const PlanResult result = check(*r);
  // The loop keeps at most one check outstanding, so the result ring (four) never fills.
  results_.push(result);
  return true;
}

}  // namespace archi
