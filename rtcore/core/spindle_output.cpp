#include "spindle_output.hpp"

namespace archi {

bool SpindleOutput::update(const Segment* running, MessageText& line) {
  const bool on = running && running->spindle == Spindle::clockwise;
  const double rpm = on ? running->spindle_rpm : 0.0;
  if (on == on_ && rpm == rpm_) return false;
  on_ = on;
  rpm_ = rpm;
  if (on) {
    line << "spindle on (M3 S";
    line.fixed(rpm, 0) << ")";
  } else {
    line << "spindle off";
  }
  return true;
}

void SpindleOutput::fill_status(StatusSnapshot& st) const {
  st.spindle_on = on_;
  st.spindle_rpm = rpm_;
}

}  // namespace archi
