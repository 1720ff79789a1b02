#include "planner.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "archi/distribution/force_distribution.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/trajectory/path.hpp"

namespace archi {

namespace {

RejectReason reason_of(PlanRefusal refusal, CommandKind kind) {
  switch (refusal) {
    case PlanRefusal::none:
      return RejectReason::none;
    case PlanRefusal::invalid_segment:
      return kind == CommandKind::program_commit ? RejectReason::program_invalid
                                                 : RejectReason::out_of_range;
    case PlanRefusal::discontinuous:
      return RejectReason::program_invalid;
    case PlanRefusal::workspace:
      return RejectReason::workspace;
    case PlanRefusal::drive_speed:
      return RejectReason::drive_speed;
    case PlanRefusal::drive_force:
      return RejectReason::drive_force;
    case PlanRefusal::cancelled:
      return RejectReason::plan_cancelled;
  }
  return RejectReason::program_invalid;
}

// A strategy change refused: the drive and the force first, so that they survive the reply's
// 119 characters; the rest of the verdict's reason (its advice on durations) does not apply.
std::string strategy_refusal(const PlanRequest& r, std::span<const Segment> chain,
                             const PlanVerdict& v, const Machine& machine) {
  if (v.code != PlanRefusal::drive_force || v.drive < 0) return v.reason;
  double into = v.time;  // the verdict's time runs from the start of chain[0]
  for (int i = 0; i < v.segment && i < static_cast<int>(chain.size()); ++i)
    into -= chain[i].duration;
  const std::string strategy(strategy_name(r.control.strategy));
  char text[kTextCapacity];
  std::snprintf(text, sizeof text,
                "%s: drive %d would need %.1f N (limit %.0f N)%s, segment %d at %.3f s; strategy "
                "unchanged",
                strategy.c_str(), v.drive + 1, v.demand, machine.limits.drive_force,
                v.under_feed_change ? " if the feed changed" : "", r.first + v.segment + 1, into);
  return text;
}

/// The request's segments, copied out of the loop's ring (this thread may allocate).
std::vector<Segment> segments_of(const PlanRequest& r) {
  std::vector<Segment> chain;
  chain.reserve(static_cast<std::size_t>(std::max(r.count, 0)));
  for (std::int32_t i = 0; i < r.count; ++i) chain.push_back(r.segments[r.first + i]);
  return chain;
}

}  // namespace

PlanResult Planner::check(const PlanRequest& r) const {
  PlanResult out;
  out.ticket = r.ticket;
  out.sequence = r.sequence;
  out.kind = r.kind;
  out.open_end = r.open_end;
  PlanVerdict verdict;
  std::vector<Segment> chain;
  std::string summary;
  PlanCheckOptions options;
  const auto started = std::chrono::steady_clock::now();
  options.cancelled = [&](std::string& why) {
    if (cancelled_up_to_.load(std::memory_order_acquire) >= r.ticket) {
      why = "cancelled by a stop before the plan check ended; nothing moved";
      return true;
    }
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() >
        max_check_time_) {
      char text[kTextCapacity];
      std::snprintf(text, sizeof text,
                    "the plan check ran past its limit of %.0f s: split the motion into shorter "
                    "programs or moves",
                    max_check_time_);
      why = text;
      return true;
    }
    return false;
  };
  try {
    if (r.kind == CommandKind::move) {
      const Segment segment =
          line_segment(from_wire(r.from), from_wire(r.to), r.duration, r.profile);
      out.segment = to_wire(segment);
      options.highest_feed = kMaxFeedOverride;
      verdict = check_plan(machine_, r.control, segment, options);
      summary = "move to " + describe_pose(segment.end);
    } else {
      const bool strategy_change = r.kind == CommandKind::select_strategy;
      if (!strategy_change && r.count <= 0) {
        out.reason = RejectReason::program_invalid;
        copy_text(out.text, "the program is empty: send its segments before program_commit");
        return out;
      }
      // A streamed batch comes with the segment before it (first > 0), checked before: only
      // its end is sampled again, where the batch must join it.
      chain = segments_of(r);
      options.start_time = r.start_time;
      options.open_end = r.open_end;
      options.first_number = r.first + 1;
      // The rest of a running motion must pass at the feed limit it runs under; a program is
      // checked up to it, finding the highest feed it passes at.
      if (strategy_change)
        options.feed_limit = r.feed_limit;
      else
        options.highest_feed = r.feed_limit;
      verdict = check_plan(machine_, r.control, chain, options);
      const int from = r.first > 0 ? r.first + 2 : 1;
      if (strategy_change)
        summary = "the rest of the motion checked under " +
                  std::string(strategy_name(r.control.strategy));
      else
        summary = r.first > 0 ? "segments " + std::to_string(from) + "–" +
                                    std::to_string(r.first + r.count) + " checked"
                              : "program of " + std::to_string(r.count) + " segments checked" +
                                    (r.open_end ? " (more to come)" : "");
    }
  } catch (const PathError& e) {
    out.reason =
        r.kind == CommandKind::move ? RejectReason::out_of_range : RejectReason::program_invalid;
    copy_text(out.text, e.what());
    return out;
  } catch (const std::exception& e) {
    // Whatever failed, the command is refused with what happened; the thread goes on.
    out.reason = RejectReason::plan_cancelled;
    copy_text(out.text, std::string("the plan check failed: ") + e.what() + "; nothing moved");
    return out;
  } catch (...) {
    out.reason = RejectReason::plan_cancelled;
    copy_text(out.text, "the plan check failed with an unknown error; nothing moved");
    return out;
  }
  out.peak_drive_speed = verdict.peak_drive_speed;
  out.peak_drive_force = verdict.peak_drive_force;
  if (!verdict.ok) {
    out.reason = reason_of(verdict.code, r.kind);
    copy_text(out.text, r.kind == CommandKind::select_strategy
                            ? strategy_refusal(r, chain, verdict, machine_)
                            : verdict.reason);
    return out;
  }
  out.ok = true;
  out.feed_limit = verdict.feed_limit;
  char peaks[80];
  std::snprintf(peaks, sizeof peaks, "; peak drive speed %.2f m/s, force %.0f N; feed ≤ %.0f %%",
                verdict.peak_drive_speed, verdict.peak_drive_force, 100.0 * out.feed_limit);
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
