#include "program_feed_limits.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi::console {
namespace {

// The three rules below are fastest_program.cpp's, which keeps them private: the plans drawn
// must be the plans run.

bool moves(const Segment& s) {
  return path_length(s) > 0.0 || std::abs(s.end.z() - s.start.z()) > 0.0;
}

bool ends_at_rest(const Segment& s) {
  return s.profile != Profile::path || !(std::abs(s.law.rate_out) > 1e-12);
}

bool on_rapid(const Segment& s, const Program& program) {
  const Block* block = program.block_at(s.source_line);
  return block != nullptr && block->motion == Motion::rapid;
}

FeedCap cap_of(const Segment& s, const Program& program, const ProgramPlanning& planning) {
  FeedCap cap;
  const Block* block = program.block_at(s.source_line);
  if (block == nullptr || !block->motion) return cap;
  if (*block->motion == Motion::rapid) return {planning.rapid_speed, planning.rapid_turn_rate};
  if (!block->feed_mm_per_min) return cap;
  const double f = *block->feed_mm_per_min * planning.feed_override;
  if (path_length(s) > 0.0)
    cap.speed = f / 60000.0;
  else
    cap.turn_rate = radians(f) / 60.0;
  return cap;
}

struct Span {
  double begin = 0.0, end = 0.0;
};

template <typename Limit>
double lowest_near(const std::vector<Span>& spans, std::size_t k, double reach, Limit limit) {
  double lowest = limit(k);
  for (std::size_t j = k; j-- > 0 && spans[j].end >= spans[k].begin - reach;)
    lowest = std::min(lowest, limit(j));
  for (std::size_t j = k + 1; j < spans.size() && spans[j].begin <= spans[k].end + reach; ++j)
    lowest = std::min(lowest, limit(j));
  return lowest;
}

// The smoothed motion lags the plan by up to the smoothing time: each cap is lowered to the
// lowest within the distance the fastest cap covers in that time, behind and ahead.
void lower_caps_near_lower_ones(const std::vector<Segment>& run, std::vector<FeedCap>& caps,
                                double smoothing_time) {
  std::vector<Span> along(run.size()), turning(run.size());
  double fastest = 0.0, fastest_turn = 0.0, at = 0.0, angle = 0.0;
  for (std::size_t k = 0; k < run.size(); ++k) {
    along[k] = {at, at += path_length(run[k])};
    turning[k] = {angle, angle += std::abs(run[k].end.z() - run[k].start.z())};
    if (std::isfinite(caps[k].speed)) fastest = std::max(fastest, caps[k].speed);
    if (std::isfinite(caps[k].turn_rate)) fastest_turn = std::max(fastest_turn, caps[k].turn_rate);
  }
  const std::vector<FeedCap> given = caps;
  for (std::size_t k = 0; k < run.size(); ++k) {
    caps[k].speed = lowest_near(along, k, fastest * smoothing_time,
                                [&](std::size_t j) { return given[j].speed; });
    caps[k].turn_rate = lowest_near(turning, k, fastest_turn * smoothing_time,
                                    [&](std::size_t j) { return given[j].turn_rate; });
  }
}

// The plan's grid points on the run's path: s of the chain → its segment, and the fraction of it.
void append_points(const std::vector<Segment>& run, const FeedPlan& plan, const Program& program,
                   ProgramFeedLimits& out) {
  std::size_t k = 0;
  for (const FeedSample& p : plan.points) {
    while (k + 1 < run.size() && p.s > plan.segment_ends[k]) ++k;
    const double from = k == 0 ? 0.0 : plan.segment_ends[k - 1];
    const double to = plan.segment_ends[k];
    const double local = to > from ? std::clamp((p.s - from) / (to - from), 0.0, 1.0) : 1.0;
    out.path.push_back(pose_along(run[k], local));
    out.limits.push_back(p.limit);
    out.rapid.push_back(on_rapid(run[k], program));
  }
}

}  // namespace

ProgramFeedLimits program_feed_limits(const Program& program, const Pose& start,
                                      const ProgramPlanning& planning, const Machine& machine,
                                      const ControlSettings& control, double force_headroom) {
  ProgramFeedLimits out;
  const PlannedProgram programmed = plan_program(program, start, planning);
  if (!programmed) return out;
  // fastest_within_check() lowers the speed headroom by half of what it lowers the force's.
  FeedHeadroom headroom;
  headroom.speed -= (headroom.force - force_headroom) / 2.0;
  headroom.force = force_headroom;
  const FeedPlanOptions options = feed_plan_options(machine, control, headroom);
  std::vector<Segment> run;
  std::vector<FeedCap> caps;
  auto flush = [&] {
    if (run.empty()) return;
    lower_caps_near_lower_ones(run, caps, planning.path.smoothing_time);
    FeedPlan plan = plan_time_optimal_chain(machine, run, caps, options);
    append_points(run, plan, program, out);
    out.plans.push_back(std::move(plan));
    run.clear();
    caps.clear();
  };
  for (const Segment& s : programmed->segments) {
    if (!moves(s)) {
      flush();
      continue;
    }
    run.push_back(s);
    caps.push_back(cap_of(s, program, planning));
    if (ends_at_rest(s)) flush();
  }
  flush();
  return out;
}

std::array<double, kFeedLimits> length_limit_shares(const ProgramFeedLimits& limits) {
  std::array<double, kFeedLimits> shares{};
  double total = 0.0;
  for (std::size_t i = 0; i + 1 < limits.path.size(); ++i) {
    const double length = (limits.path[i + 1] - limits.path[i]).head<2>().norm();
    shares[static_cast<std::size_t>(limits.limits[i])] += length;
    total += length;
  }
  if (total > 0.0)
    for (double& s : shares) s /= total;
  return shares;
}

}  // namespace archi::console
