#pragma once
// The spindle output (M3/M5 with S): on, clockwise, at the rpm of the program's segment that
// runs, off otherwise. Core says which segment runs (none unless a program runs with the drives
// on: a stop, a fault or the program's end turn it off) and drives the output when it changes.
// Real-time: no allocation, no lock.
#include "archi/protocol/status.hpp"
#include "archi/trajectory/segment.hpp"
#include "fixed_text.hpp"

namespace archi {

class SpindleOutput {
 public:
  /// The spindle `running` asks for (nullptr: off). True if that changes it: `line` then has
  /// the log line ("spindle on (M3 S12000)", "spindle off"). Real-time.
  bool update(const Segment* running, MessageText& line);

  bool on() const { return on_; }
  double rpm() const { return rpm_; }  ///< 0 when off

  /// The status's spindle fields.
  void fill_status(StatusSnapshot& st) const;

 private:
  bool on_ = false;
  double rpm_ = 0.0;
};

}  // namespace archi
