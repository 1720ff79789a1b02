// archi-plan-memory: the peak memory (VmHWM) and time of archi-ctl run's client-side planning
// of a program file: read line by line and planned in windows within the default machine's
// limits (plan_in_windows.hpp), the segments counted and dropped, as archi-ctl's first pass
// does; or, with --whole, parsed whole and planned whole (plan_within_limits.hpp), as before.
// With --fastest, at the time-optimal feed: in windows (fastest_in_windows.hpp), or with
// --whole too, parsed whole and planned whole (fastest_program.hpp).
// Development tooling, not a test: generate the programs with
//   python3 resources/programs/make-cam-contour.py --rounds 1000 > /tmp/cam-1e6.ngc
// and run: archi-plan-memory /tmp/cam-1e6.ngc [--whole] [--fastest]
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>

#include "archi/config/machine_config.hpp"
#include "archi/program/fastest_in_windows.hpp"
#include "archi/program/fastest_program.hpp"
#include "archi/program/plan_in_windows.hpp"
#include "archi/program/plan_within_limits.hpp"

namespace {

/// kB: the process's peak resident set (VmHWM in /proc/self/status).
long peak_resident_kb() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

int fail(const archi::ProgramError& e) {
  std::cerr << "archi-plan-memory: " << archi::to_string(e) << "\n";
  return 1;
}

/// What a plan counted: segments, windows, blocks (held at most, or the program's), its verdict.
struct Counts {
  std::size_t segments = 0, windows = 0, blocks = 0;
  bool ok = true;
};

/// Plans what a windowed planner (WindowedPlanner, WindowedFastestPlanner) gives to its end,
/// each window's segments dropped: its counts, or the first error.
template <class Planner>
std::optional<archi::ProgramError> plan_to_end(Planner& planner, Counts& counts) {
  while (!planner.done())
    if (const auto part = planner.next(); !part) return part.error();
  counts = {planner.committed(), planner.windows(), planner.most_blocks(), planner.verdict().ok};
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace archi;
  bool whole = false, fastest = false, known = argc >= 2;
  for (int i = 2; i < argc; ++i) {
    const std::string_view option(argv[i]);
    whole = whole || option == "--whole";
    fastest = fastest || option == "--fastest";
    known = known && (option == "--whole" || option == "--fastest");
  }
  if (!known) {
    std::cerr << "usage: archi-plan-memory PROGRAM.ngc [--whole] [--fastest]\n";
    return 2;
  }
  const MachineConfig config;
  ProgramPlanning planning;
  planning.path = config.path;
  const Pose start(1.15, -0.55, 0.0);
  const auto t0 = std::chrono::steady_clock::now();
  Counts counts;
  auto& [segments, windows, blocks, ok] = counts;
  if (whole && fastest) {
    const ParsedProgram program = load_program(argv[1]);
    if (!program) return fail(program.error());
    blocks = program->blocks.size();
    const FastestProgram plan =
        fastest_program(*program, start, planning, config.machine, config.control);
    if (!plan.planned) return fail(plan.planned.error());
    segments = plan.planned->segments.size();
    ok = plan.verdict.ok;
  } else if (fastest) {
    ProgramResult<BlockSource> source = read_blocks(argv[1]);
    if (!source) return fail(source.error());
    WindowedFastestPlanner planner(std::move(source).value(), start, planning,
                                   LimitCheck{config.machine, config.control, {}});
    if (const auto error = plan_to_end(planner, counts)) return fail(*error);
  } else if (whole) {
    const ParsedProgram program = load_program(argv[1]);
    if (!program) return fail(program.error());
    blocks = program->blocks.size();
    const LimitedPlan plan =
        plan_within_limits(*program, start, planning, config.machine, config.control);
    if (!plan.planned) return fail(plan.planned.error());
    segments = plan.planned->segments.size();
    ok = plan.verdict.ok;
  } else {
    ProgramResult<BlockSource> source = read_blocks(argv[1]);
    if (!source) return fail(source.error());
    WindowedPlanner planner(std::move(source).value(), start, planning,
                            LimitCheck{config.machine, config.control, {}});
    if (const auto error = plan_to_end(planner, counts)) return fail(*error);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s%s %s: %zu segments%s, %zu %s, plan check %s, %.1f s, peak RSS %.1f MB\n",
              whole ? "whole" : "windowed", fastest ? " time-optimal" : "", argv[1], segments,
              whole ? "" : (" in " + std::to_string(windows) + " windows").c_str(), blocks,
              whole ? "blocks" : "blocks held at most", ok ? "passed" : "refused", seconds,
              static_cast<double>(peak_resident_kb()) / 1024.0);
  return 0;
}
