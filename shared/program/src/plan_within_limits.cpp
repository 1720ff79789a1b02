#include "archi/program/plan_within_limits.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "archi/model/jacobian.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

constexpr double kNear = 0.01;    ///< m: the lines slowed are those whose path passes this near
constexpr double kMargin = 0.97;  ///< aim this far under the limit

/// The factor on F that brings `demand` under `limit`: speeds scale with the feed; forces are
/// taken to scale with its square (the acceleration across the path, v² / r), conservative
/// where the force does not come from the feed at all.
double factor(const PlanVerdict& v, const Limits& limits) {
  if (v.code == PlanRefusal::drive_speed) return kMargin * limits.drive_speed / v.demand;
  return std::sqrt(kMargin * limits.drive_force / v.demand);
}

/// The block of program line `line` among `blocks` (in line order), or nullptr.
const Block* block_at(std::span<const Block> blocks, int line) {
  const auto b = std::lower_bound(blocks.begin(), blocks.end(), line,
                                  [](const Block& block, int l) { return block.line < l; });
  return b != blocks.end() && b->line == line ? &*b : nullptr;
}

}  // namespace

void slow_for_drive_speed(std::span<const Block> blocks, std::span<const Segment> segments,
                          const Machine& machine, ProgramPlanning& planning, int from_line) {
  for (const Segment& s : segments) {
    if (s.profile != Profile::path || s.source_line < std::max(from_line, 0)) continue;
    const Setpoint mid = sample(s, 0.5 * s.duration);
    const double speed = mid.velocity.head<2>().norm();
    const std::optional<Jacobian> jm = jacobian(machine.geometry, mid.pose);
    if (!(speed > 1e-9) || !jm) continue;  // the plan check says what is wrong there
    const double per_path_speed = (*jm * mid.velocity).cwiseAbs().maxCoeff() / speed;
    const Block* block = block_at(blocks, s.source_line);
    if (!block || !block->feed_mm_per_min) continue;
    const double feed = *block->feed_mm_per_min / 60000.0 * planning.feed_override;
    const double allowed = kMargin * machine.limits.drive_speed / per_path_speed;
    if (allowed >= feed) continue;
    const auto it = planning.line_feed_scale.emplace(s.source_line, 1.0).first;
    it->second = std::min(it->second, allowed / feed);
  }
}

bool slow_near_refusal(const PlanVerdict& verdict, const Segment& refused,
                       std::span<const Segment> segments, const Limits& limits,
                       ProgramPlanning& planning, int from_line) {
  const bool feed_limited =
      verdict.code == PlanRefusal::drive_speed || verdict.code == PlanRefusal::drive_force;
  if (verdict.ok || !feed_limited || refused.profile != Profile::path) return false;
  const double f = std::min(0.95, factor(verdict, limits));
  const Eigen::Vector2d at = verdict.pose.head<2>();
  for (const Segment& s : segments) {
    if (s.profile != Profile::path || s.source_line < std::max(from_line, 0)) continue;
    if ((s.start.head<2>() - at).norm() > kNear && (s.end.head<2>() - at).norm() > kNear) continue;
    const auto it = planning.line_feed_scale.emplace(s.source_line, 1.0).first;
    it->second *= f;
  }
  return true;
}

LimitedPlan plan_within_limits(const Program& program, const Pose& start,
                               const ProgramPlanning& planning, const Machine& machine,
                               const ControlSettings& control, const PlanCheckOptions& options) {
  LimitedPlan r{plan_program(program, start, planning), {}, planning, 0};
  if (r.planned) {
    slow_for_drive_speed(program.blocks, r.planned->segments, machine, r.planning);
    if (!r.planning.line_feed_scale.empty()) {
      r.planned = plan_program(program, start, r.planning);
      ++r.replans;
    }
  }
  for (;;) {
    if (!r.planned) return r;
    const std::vector<Segment>& segments = r.planned->segments;
    r.verdict = check_plan(machine, control, segments, options);
    if (r.verdict.ok || r.replans >= kMostLimitReplans || r.verdict.segment < 0 ||
        !slow_near_refusal(r.verdict, segments[static_cast<std::size_t>(r.verdict.segment)],
                           segments, machine.limits, r.planning))
      return r;
    r.planned = plan_program(program, start, r.planning);
    ++r.replans;
  }
}

}  // namespace archi
