#include "run_program.hpp"

#include <signal.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <csignal>
#include <iomanip>
#include <iostream>
#include <span>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "archi/program/fastest_in_windows.hpp"
#include "archi/program/plan_in_windows.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/program/planned_segments.hpp"
#include "archi/program/run_from_line.hpp"
#include "archi/protocol/layout.hpp"
#include "archi/protocol/program_feed.hpp"
#include "ctl_errors.hpp"
#include "motion_wait.hpp"
#include "program_text.hpp"
#include "report.hpp"
#include "run_progress.hpp"

namespace archi::ctl {
namespace {

/// The highest feed the core grants the program it accepted (StatusSnapshot::feed_limit), from
/// the first status that shows it checked (published about every 10 ms).
double granted_feed_limit(const CoreClient& core) {
  for (int i = 0; i < 50; ++i) {
    const StatusSnapshot s = core.status();
    if (s.program != ProgramState::empty && s.program != ProgramState::loading) return s.feed_limit;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return core.status().feed_limit;
}

using namespace std::chrono_literals;

volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void on_interrupt(int /*signal*/) { g_interrupted = 1; }

/// Ctrl-C sets a flag that the run loop reads, for as long as the object lives.
class InterruptFlag {
 public:
  InterruptFlag() {
    g_interrupted = 0;
    struct sigaction a {};
    a.sa_handler = on_interrupt;
    sigemptyset(&a.sa_mask);
    sigaction(SIGINT, &a, &previous_);
  }
  ~InterruptFlag() { sigaction(SIGINT, &previous_, nullptr); }
  InterruptFlag(const InterruptFlag&) = delete;
  InterruptFlag& operator=(const InterruptFlag&) = delete;
  bool raised() const { return g_interrupted != 0; }

 private:
  struct sigaction previous_ {};
};

/// The 1-based segment a plan-check refusal names ("..., segment 12 at 0.031 s: ..."), or 0.
int named_segment(std::string_view text) {
  constexpr std::string_view kWord = "segment ";
  const auto at = text.rfind(kWord);
  if (at == std::string_view::npos) return 0;
  const char* first = text.data() + at + kWord.size();
  int segment = 0;
  std::from_chars(first, text.data() + text.size(), segment);
  return segment;
}

/// "line 30 [N30 G1 X1187.998 ...]", or "its start" before any line was seen running.
std::string line_named(RunProgress& progress, int line) {
  if (line < 1) return "its start";
  return "line " + std::to_string(line) + " [" + progress.line_text(line) + "]";
}

int refused(const std::filesystem::path& file, const ProgramError& e) {
  std::cerr << "archi-ctl: " << file.string() << ": " << to_string(e) << "\n";
  return kRefused;
}

/// The core's refusal of a command of the run, with the program line it names, if any.
int refused(const CommandReply& r, const char* what, RunProgress& progress) {
  std::cerr << "archi-ctl: " << what << " refused (" << reject_reason_name(r.reason) << ")";
  const int segment = named_segment(r.message());
  const int line = segment >= 1 ? progress.line_of_segment(segment - 1) : -1;
  if (line >= 0) std::cerr << " at " << line_named(progress, line);
  std::cerr << ": " << r.message() << "\n";
  return kRefused;
}

/// The live line on a terminal; nothing elsewhere.
class LiveLine {
 public:
  explicit LiveLine(bool terminal) : terminal_(terminal) {}
  void show(const std::string& text) {
    const auto now = std::chrono::steady_clock::now();
    if (!terminal_ || now - shown_ < 100ms) return;
    shown_ = now;
    std::cout << "\r" << text << "\x1b[K" << std::flush;
    visible_ = true;
  }
  /// Before any other output: clears the live line.
  void clear() {
    if (!visible_) return;
    std::cout << "\r\x1b[K" << std::flush;
    visible_ = false;
  }

 private:
  bool terminal_;
  bool visible_ = false;
  std::chrono::steady_clock::time_point shown_{};
};

/// Ctrl-C during the run: stop along the path, wait for rest.
int stop_on_interrupt(CoreClient& core, RunProgress& progress) {
  std::cout << "interrupted at " << line_named(progress, progress.line())
            << ": stopping the program along its path\n";
  const CommandReply r = core.stop_program();
  if (!r.accepted) std::cout << "stop: " << r.message() << "\n";
  const int rc = wait_for_rest(core, 10.0);
  return rc == 0 ? kInterrupted : rc;
}

/// Follows the started program until it ends, faults, is stopped or interrupted.
int follow(CoreClient& core, ProgramFeed& feed, const PlannedSegments* planned,
           RunProgress& progress, const InterruptFlag& interrupt, const Pose& end,
           std::uint64_t started_at) {
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  LiveLine live(isatty(STDOUT_FILENO) == 1);
  std::vector<TelemetrySample> batch(kTelemetryRingSize);
  bool stopping_seen = false;
  for (;;) {
    core.heartbeat();
    if (!core.core_alive()) {
      live.clear();
      throw CoreLost("core lost while running the program at " +
                     line_named(progress, progress.line()));
    }
    if (interrupt.raised()) {
      live.clear();
      return stop_on_interrupt(core, progress);
    }
    const StatusSnapshot s = core.status();
    const TelemetryRead read = core.read_telemetry(batch);
    progress.advance(std::span(batch.data(), read.count), s.period);
    // The reply can arrive before the status of its tick is published: judge only later ones.
    if (s.tick <= started_at + 2) {
      std::this_thread::sleep_for(2ms);
      continue;
    }
    progress.observe(s);
    if (const auto topped = feed.top_up(core, s); topped && !topped->accepted) {
      live.clear();
      if (const auto e = planned ? planned->error() : std::nullopt)
        std::cerr << "archi-ctl: the program's next part could not be planned (" << to_string(*e)
                  << "; was the file changed while it ran?); stopping it along its path\n";
      else
        std::cerr << "archi-ctl: the core refused the program's next part ("
                  << reject_reason_name(topped->reason) << "): " << topped->message()
                  << "; stopping it along its path\n";
      const CommandReply stop = core.stop_program();
      if (!stop.accepted) std::cerr << "stop: " << stop.message() << "\n";
      wait_for_rest(core, 10.0);
      return kRefused;
    }
    if (s.state == CoreState::fault) {
      live.clear();
      std::cerr << "archi-ctl: fault at " << line_named(progress, progress.line()) << ": "
                << fault_name(s.fault) << ": " << s.fault_message() << "\n";
      return kRefused;
    }
    stopping_seen = stopping_seen || s.state == CoreState::stopping;
    if (!in_motion(s.state)) {
      live.clear();
      const bool at_end = !stopping_seen && (from_wire(s.setpoint) - end).norm() < 1e-6;
      if (!at_end) {
        std::cerr << "archi-ctl: the program stopped at " << line_named(progress, progress.line())
                  << " before its end (stopped by another client?), at rest at "
                  << pose_for_operator(s.pose) << "\n";
        return kRefused;
      }
      std::cout << std::fixed << std::setprecision(1) << "program done in " << elapsed()
                << " s: at rest at " << pose_for_operator(s.pose);
      if (feed.streams())
        std::cout << "; streamed in " << feed.batches() << " parts, held " << s.program_starved
                  << " times for want of the next";
      std::cout << "\n";
      return 0;
    }
    live.show(progress.summary(elapsed()));
    std::this_thread::sleep_for(20ms);
  }
}

/// The program's blocks as run, read from the file line by line: all of them, or those of
/// blocks_from_line from a chosen line.
ProgramResult<BlockSource> blocks_to_run(const RunRequest& request, const Pose& start,
                                         const WorkOffsets& offsets) {
  ProgramResult<BlockSource> file = read_blocks(request.file);
  if (!file || !request.from_line) return file;
  ProgramResult<BlocksFromLine> from =
      blocks_from_line(std::move(file).value(), *request.from_line, start, offsets);
  if (!from) return from.error();
  return std::move(from).value().blocks;
}

/// A plan the core is to run, however it was made.
struct RunPlan {
  std::size_t segments = 0;
  double duration = 0.0;  ///< s at 100 % feed
  Pose end = Pose::Zero();
  bool fastest = false;
};

/// Loads, starts and follows a planned program.
int run_planned(CoreClient& core, const RunRequest& request, const RunPlan& plan, ProgramFeed& feed,
                const PlannedSegments* planned, RunProgress& progress) {
  if (feed.streams() && !request.wait) {
    std::cerr << "archi-ctl: " << request.file.string() << ": " << plan.segments
              << " segments, more than the core's queue of " << kProgramCapacity
              << ": archi-ctl streams it while it runs, so run it without --no-wait\n";
    return kRefused;
  }
  const InterruptFlag interrupt;
  const CommandReply loaded = feed.load(core);
  if (!loaded.accepted) return refused(loaded, "program", progress);
  if (interrupt.raised()) {
    std::cout << "interrupted before the start: the program is loaded, nothing moved\n";
    return kInterrupted;
  }
  const CommandReply override = core.set_feed_override(request.feed_override);
  if (!override.accepted) return refused(override, "feed override", progress);
  core.skip_telemetry();
  const std::uint64_t sent_at = core.status().tick;
  const CommandReply started = core.start_program();
  if (!started.accepted) return refused(started, "start", progress);
  std::cout << std::fixed << std::setprecision(1) << "running " << request.file.string()
            << (request.from_line ? " from line " + std::to_string(*request.from_line) : "") << ": "
            << plan.segments << " segments, " << plan.duration << " s at 100 % "
            << (plan.fastest ? "of the time-optimal feed" : "feed") << ", feed override "
            << 100.0 * request.feed_override << " %";
  if (const double limit = granted_feed_limit(core); limit < request.feed_override)
    std::cout << ", run at " << 100.0 * limit << " % (the most its plan check covered)";
  std::cout << "\n";
  if (!request.wait) {
    std::cout << "started: the core runs it to its end (--no-wait)\n";
    return 0;
  }
  return follow(core, feed, planned, progress, interrupt, plan.end, sent_at);
}

/// Plans the program with the planners `planner()` makes: once through to the end before
/// anything moves (its errors, its length, time and end; at the time-optimal feed, its plan
/// check), then again while it runs.
template <typename MakePlanner>
int run_in_windows(CoreClient& core, const RunRequest& request, bool fastest,
                   const MakePlanner& planner) {
  RunPlan plan;
  {
    auto first = planner();
    if (!first) return refused(request.file, first.error());
    // A long program takes a while (about 100 s for 10⁶ lines): how far it has come.
    LiveLine live(isatty(STDOUT_FILENO) == 1);
    const auto t0 = std::chrono::steady_clock::now();
    while (!first->done()) {
      const ProgramResult<std::span<const Segment>> part = first.value().next();
      if (!part) {
        live.clear();
        return refused(request.file, part.error());
      }
      if (part->empty()) continue;
      std::ostringstream checking;
      checking << std::fixed << std::setprecision(1) << "checking " << request.file.string()
               << ": line " << part->back().source_line << ", " << first->committed()
               << " segments, " << first->duration() << " s of motion, "
               << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
               << " s so far";
      live.show(checking.str());
    }
    live.clear();
    if (fastest && !first->verdict().ok) {
      std::cerr << "archi-ctl: " << request.file.string()
                << ": no time-optimal feed passes the plan check: " << first->verdict().reason
                << "\n";
      return kRefused;
    }
    plan = {first->committed(), first->duration(), first->end(), fastest};
  }
  auto again = planner();
  if (!again) return refused(request.file, again.error());
  RunProgress progress(plan.segments, plan.duration, ctl::ProgramText(request.file));
  PlannedSegments segments(std::move(again).value(), plan.segments,
                           [&](std::span<const Segment> part) { progress.sent(part); });
  ProgramFeed feed(segments);
  return run_planned(core, request, plan, feed, &segments, progress);
}

}  // namespace

int run_program(CoreClient& core, const RunRequest& request) {
  // In the core's work coordinates, within the drives' limits as the core will check them (its
  // strategy and preload).
  const StatusSnapshot status = core.status();
  const Pose start = from_wire(status.setpoint);
  ProgramPlanning planning;
  planning.path = request.config.path;
  planning.work_offsets = status.work_offsets;
  ControlSettings control = request.config.control;
  control.strategy = status.strategy;
  control.preload = status.preload;
  // Planned in windows within the drives' limits, from the file line by line: at the
  // programmed feed (plan_in_windows.hpp) or at the time-optimal feed (fastest_in_windows.hpp).
  const LimitCheck limits{request.config.machine, control, {}};
  if (request.config.path.feed_planning == FeedPlanning::time_optimal)
    return run_in_windows(core, request, true, [&]() -> ProgramResult<WindowedFastestPlanner> {
      ProgramResult<BlockSource> source = blocks_to_run(request, start, status.work_offsets);
      if (!source) return source.error();
      return WindowedFastestPlanner(std::move(source).value(), start, planning, limits);
    });
  return run_in_windows(core, request, false, [&]() -> ProgramResult<WindowedPlanner> {
    ProgramResult<BlockSource> source = blocks_to_run(request, start, status.work_offsets);
    if (!source) return source.error();
    return WindowedPlanner(std::move(source).value(), start, planning, limits);
  });
}

}  // namespace archi::ctl
