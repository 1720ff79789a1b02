#include "archi/program/plan_within_limits.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "archi/model/jacobian.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

constexpr int kMostReplans = 12;
constexpr double kNear = 0.01;    ///< m: the lines slowed are those whose path passes this near
constexpr double kMargin = 0.97;  ///< aim this far under the limit

/// The factor on F that brings `demand` under `limit`: speeds scale with the feed; forces are
/// taken to scale with its square (the acceleration across the path, v² / r), conservative
/// where the force does not come from the feed at all.
double factor(const PlanVerdict& v, const Limits& limits) {
  if (v.code == PlanRefusal::drive_speed) return kMargin * limits.drive_speed / v.demand;
  return std::sqrt(kMargin * limits.drive_force / v.demand);
}

/// Where the blended path's F would drive a drive faster than its limit: for every feed
/// segment, the drives' speed per unit of path speed, max_i |(J_m ẋ)_i| / |ẋ_xy| (trajectory
/// direction at mid-segment), gives the fastest feed the drives allow there; each line gets the
/// factor that brings its F under that.
void slow_for_drive_speed(const Program& program, const std::vector<Segment>& segments,
                          const Machine& machine, ProgramPlanning& planning) {
  for (const Segment& s : segments) {
    if (s.profile != Profile::path || s.source_line < 0) continue;
    const Setpoint mid = sample(s, 0.5 * s.duration);
    const double speed = mid.velocity.head<2>().norm();
    const std::optional<Jacobian> jm = jacobian(machine.geometry, mid.pose);
    if (!(speed > 1e-9) || !jm) continue;  // the plan check says what is wrong there
    const double per_path_speed = (*jm * mid.velocity).cwiseAbs().maxCoeff() / speed;
    const Block* block = program.block_at(s.source_line);
    if (!block || !block->feed_mm_per_min) continue;
    const double feed = *block->feed_mm_per_min / 60000.0 * planning.feed_override;
    const double allowed = kMargin * machine.limits.drive_speed / per_path_speed;
    if (allowed >= feed) continue;
    const auto it = planning.line_feed_scale.emplace(s.source_line, 1.0).first;
    it->second = std::min(it->second, allowed / feed);
  }
}

}  // namespace

LimitedPlan plan_within_limits(const Program& program, const Pose& start,
                               const ProgramPlanning& planning, const Machine& machine,
                               const ControlSettings& control, const PlanCheckOptions& options) {
  LimitedPlan r{plan_program(program, start, planning), {}, planning, 0};
  if (r.planned) {
    slow_for_drive_speed(program, r.planned->segments, machine, r.planning);
    if (!r.planning.line_feed_scale.empty()) {
      r.planned = plan_program(program, start, r.planning);
      ++r.replans;
    }
  }
  for (;;) {
    if (!r.planned) return r;
    const std::vector<Segment>& segments = r.planned->segments;
    r.verdict = check_plan(machine, control, segments, options);
    const bool feed_limited =
        r.verdict.code == PlanRefusal::drive_speed || r.verdict.code == PlanRefusal::drive_force;
    if (r.verdict.ok || !feed_limited || r.replans >= kMostReplans || r.verdict.segment < 0 ||
        segments[static_cast<std::size_t>(r.verdict.segment)].profile != Profile::path)
      return r;
    const double f = std::min(0.95, factor(r.verdict, machine.limits));
    const Eigen::Vector2d at = r.verdict.pose.head<2>();
    for (const Segment& s : segments) {
      if (s.profile != Profile::path || s.source_line < 0) continue;
      if ((s.start.head<2>() - at).norm() > kNear && (s.end.head<2>() - at).norm() > kNear)
        continue;
      const auto it = r.planning.line_feed_scale.emplace(s.source_line, 1.0).first;
      it->second *= f;
    }
    r.planned = plan_program(program, start, r.planning);
    ++r.replans;
  }
}

}  // namespace archi
