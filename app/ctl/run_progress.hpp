#pragma once
// archi-ctl run: how far a running program is, and the one line that shows it.
//
// The core publishes the running segment and its source line, not the time within the
// segment. The program's own time (the time at 100 % feed) advances by feed · period each
// tick, which the telemetry carries: summed over the samples read and kept within the
// running segment's span, it gives the part of the program done whatever the override,
// pauses included.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "archi/program/plan_program.hpp"
#include "archi/protocol/status.hpp"
#include "archi/protocol/telemetry.hpp"

namespace archi {

class RunProgress {
 public:
  /// `motion` as loaded into the core; `lines` the program's text, line 1 first.
  RunProgress(const PlannedMotion& motion, std::vector<std::string> lines);

  /// Telemetry read since the previous call (`period_s`: the core's control period).
  void advance(std::span<const TelemetrySample> samples, double period_s);
  /// The core's status: the running segment bounds the program time reached.
  void observe(const StatusSnapshot& status);

  int line() const { return line_; }                  ///< last running line seen, −1 before
  double program_time() const { return program_s_; }  ///< s of the program done (100 % feed)
  double total_time() const { return total_s_; }      ///< s of the program (100 % feed)
  /// The text of program line `line`, trimmed, at most `width` characters.
  std::string line_text(int line, std::size_t width = 48) const;
  /// "line 30 [N30 G1 X1187.998 …]  segment 12/1063  4.0 % of 12.4 s  elapsed 0.6 s", and
  /// for a streamed program "  queue 7168  held 0×": the checked segments ahead of the
  /// running one, and how often the program ran dry and held.
  std::string summary(double elapsed_s) const;
  /// Times a streamed program ran dry and held until its next part came.
  std::uint32_t starved() const { return starved_; }

 private:
  bool streams_ = false;
  int queued_ = 0;
  std::uint32_t starved_ = 0;
  std::vector<double> starts_;  ///< program time at which each segment starts
  std::vector<std::string> lines_;
  double total_s_ = 0.0;
  double program_s_ = 0.0;
  int segment_ = -1;
  int line_ = -1;
};

}  // namespace archi
