#pragma once
// archi-ctl run: how far a running program is, and the one line that shows it.
//
// The core publishes the running segment and its source line, not the time within the
// segment. The program's own time (the time at 100 % feed) advances by feed · period each
// tick, which the telemetry carries: summed over the samples read and kept within the
// running segment's span, it gives the part of the program done whatever the override,
// pauses included. It holds the segments sent and not yet run, not the program.
#include <cstdint>
#include <deque>
#include <span>
#include <string>

#include "archi/protocol/status.hpp"
#include "archi/protocol/telemetry.hpp"
#include "archi/trajectory/segment.hpp"
#include "program_text.hpp"

namespace archi {

class RunProgress {
 public:
  /// A program of `segments` segments lasting `total_s` (100 % feed), whose text is `text`.
  RunProgress(std::size_t segments, double total_s, ctl::ProgramText text);

  /// Segments sent to the core, in the program's order.
  void sent(std::span<const Segment> segments);
  /// The line of segment `index` (0-based) if it was sent and has not run yet; −1 otherwise.
  int line_of_segment(std::size_t index) const;

  /// Telemetry read since the previous call (`period_s`: the core's control period).
  void advance(std::span<const TelemetrySample> samples, double period_s);
  /// The core's status: the running segment bounds the program time reached.
  void observe(const StatusSnapshot& status);

  int line() const { return line_; }                  ///< last running line seen, −1 before
  double program_time() const { return program_s_; }  ///< s of the program done (100 % feed)
  double total_time() const { return total_s_; }      ///< s of the program (100 % feed)
  /// The text of program line `line`, trimmed, at most `width` characters.
  std::string line_text(int line, std::size_t width = 48);
  /// "line 30 [N30 G1 X1187.998 …]  segment 12/1063  4.0 % of 12.4 s  elapsed 0.6 s", and
  /// for a streamed program "  queue 7168  held 0×": the checked segments ahead of the
  /// running one, and how often the program ran dry and held.
  std::string summary(double elapsed_s);
  /// Times a streamed program ran dry and held until its next part came.
  std::uint32_t starved() const { return starved_; }

 private:
  bool streams_ = false;
  int queued_ = 0;
  std::uint32_t starved_ = 0;
  struct Sent {
    double start_s;  ///< program time at which it starts
    int line;
  };
  std::deque<Sent> sent_;  ///< from the running segment on, the last one's end after them
  std::size_t first_ = 0;  ///< index of sent_.front() in the program
  std::size_t segments_ = 0;
  double sent_s_ = 0.0;  ///< program time at the end of what was sent
  ctl::ProgramText text_;
  double total_s_ = 0.0;
  double program_s_ = 0.0;
  int segment_ = -1;
  int line_ = -1;
};

}  // namespace archi
