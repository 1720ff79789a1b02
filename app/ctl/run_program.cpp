#include "run_program.hpp"

#include <signal.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <csignal>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "archi/program/fastest_program.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/program/plan_within_limits.hpp"
#include "archi/program/run_from_line.hpp"
#include "archi/protocol/layout.hpp"
#include "archi/protocol/program_feed.hpp"
#include "ctl_errors.hpp"
#include "motion_wait.hpp"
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

std::vector<std::string> read_lines(const std::filesystem::path& file) {
  std::vector<std::string> lines;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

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
std::string line_named(const RunProgress& progress, int line) {
  if (line < 1) return "its start";
  return "line " + std::to_string(line) + " [" + progress.line_text(line) + "]";
}

int refused(const std::filesystem::path& file, const ProgramError& e) {
  std::cerr << "archi-ctl: " << file.string() << ": " << to_string(e) << "\n";
  return kRefused;
}

/// The core's refusal of a command of the run, with the program line it names, if any.
int refused(const CommandReply& r, const char* what, const RunProgress& progress,
            const PlannedMotion& motion) {
  std::cerr << "archi-ctl: " << what << " refused (" << reject_reason_name(r.reason) << ")";
  const int segment = named_segment(r.message());
  if (segment >= 1 && static_cast<std::size_t>(segment) <= motion.segments.size())
    std::cerr << " at " << line_named(progress, motion.segments[segment - 1].source_line);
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
int stop_on_interrupt(CoreClient& core, const RunProgress& progress) {
  std::cout << "interrupted at " << line_named(progress, progress.line())
            << ": stopping the program along its path\n";
  const CommandReply r = core.stop_program();
  if (!r.accepted) std::cout << "stop: " << r.message() << "\n";
  const int rc = wait_for_rest(core, 10.0);
  return rc == 0 ? kInterrupted : rc;
}

/// Follows the started program until it ends, faults, is stopped or interrupted.
int follow(CoreClient& core, ProgramFeed& feed, RunProgress& progress,
           const InterruptFlag& interrupt, const Pose& end, std::uint64_t started_at) {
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

}  // namespace

int run_program(CoreClient& core, const RunRequest& request) {
  const ParsedProgram parsed = load_program(request.file);
  if (!parsed) return refused(request.file, parsed.error());
  // In the core's work coordinates, within the drives' limits as the core will check them (its
  // strategy and preload).
  const StatusSnapshot status = core.status();
  const Pose start = from_wire(status.setpoint);
  ProgramResult<Program> program = *parsed;
  if (request.from_line) {
    ProgramResult<ProgramFromLine> from =
        program_from_line(*parsed, *request.from_line, start, status.work_offsets);
    if (!from) return refused(request.file, from.error());
    program = std::move(from).value().program;
  }
  if (!program) return refused(request.file, program.error());
  ProgramPlanning planning;
  planning.path = request.config.path;
  planning.work_offsets = status.work_offsets;
  ControlSettings control = request.config.control;
  control.strategy = status.strategy;
  control.preload = status.preload;
  const bool fastest = request.config.path.feed_planning == FeedPlanning::time_optimal;
  PlannedProgram planned = ProgramError{};
  if (fastest) {
    const FastestProgram f =
        fastest_program(*program, start, planning, request.config.machine, control);
    if (f.planned && !f.verdict.ok) {
      std::cerr << "archi-ctl: " << request.file.string()
                << ": no time-optimal feed passes the plan check: " << f.verdict.reason << "\n";
      return kRefused;
    }
    planned = f.planned;
  } else {
    planned =
        plan_within_limits(*program, start, planning, request.config.machine, control).planned;
  }
  if (!planned) return refused(request.file, planned.error());
  const PlannedMotion& motion = *planned;
  RunProgress progress(motion, read_lines(request.file));

  ProgramFeed feed(motion.segments);
  if (feed.streams() && !request.wait) {
    std::cerr << "archi-ctl: " << request.file.string() << ": " << motion.segments.size()
              << " segments, more than the core's queue of " << kProgramCapacity
              << ": archi-ctl streams it while it runs, so run it without --no-wait\n";
    return kRefused;
  }
  const InterruptFlag interrupt;
  const CommandReply loaded = feed.load(core);
  if (!loaded.accepted) return refused(loaded, "program", progress, motion);
  if (interrupt.raised()) {
    std::cout << "interrupted before the start: the program is loaded, nothing moved\n";
    return kInterrupted;
  }
  const CommandReply override = core.set_feed_override(request.feed_override);
  if (!override.accepted) return refused(override, "feed override", progress, motion);
  core.skip_telemetry();
  const std::uint64_t sent_at = core.status().tick;
  const CommandReply started = core.start_program();
  if (!started.accepted) return refused(started, "start", progress, motion);
  std::cout << std::fixed << std::setprecision(1) << "running " << request.file.string()
            << (request.from_line ? " from line " + std::to_string(*request.from_line) : "") << ": "
            << motion.segments.size() << " segments, " << motion.duration() << " s at 100 % "
            << (fastest ? "of the time-optimal feed" : "feed") << ", feed override "
            << 100.0 * request.feed_override << " %";
  if (const double limit = granted_feed_limit(core); limit < request.feed_override)
    std::cout << ", run at " << 100.0 * limit << " % (the most its plan check covered)";
  std::cout << "\n";
  if (!request.wait) {
    std::cout << "started: the core runs it to its end (--no-wait)\n";
    return 0;
  }
  return follow(core, feed, progress, interrupt, motion.end, sent_at);
}

}  // namespace archi::ctl
