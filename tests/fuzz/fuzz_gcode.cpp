// Machining programs are user files: parse_program and plan_program take any text and must
// either return an error with a line and a message, or a chain of segments the core can run
// (finite, positive durations, each starting where the previous one ended), never crash.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "archi/program/parse_program.hpp"
#include "archi/program/plan_program.hpp"

namespace {

void require(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace archi;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const ParsedProgram parsed = parse_program(text);
  if (!parsed) {
    require(!parsed.error().message.empty() && parsed.error().line >= 1);
    return 0;
  }
  static const Pose start{0.95, -0.5, radians(90.0)};
  const PlannedProgram planned = plan_program(parsed, start, ProgramPlanning{});
  if (!planned) {
    require(!planned.error().message.empty() && planned.error().line >= 0);
    return 0;
  }
  Pose at = start;
  for (const Segment& s : planned->segments) {
    require(std::isfinite(s.duration) && s.duration > 0.0);
    require(s.start.allFinite() && s.end.allFinite());
    require((s.start - at).cwiseAbs().maxCoeff() < 1e-9 * (1.0 + at.cwiseAbs().maxCoeff()));
    require(s.source_line >= 1);
    at = s.end;
  }
  require(planned->segments.size() <= ProgramPlanning{}.max_segments);
  return 0;
}
