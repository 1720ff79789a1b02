#include "homing_sequence.hpp"

#include <cmath>
#include <cstring>

namespace archi {

HomingSequence::HomingSequence(bool homed) : homed_(homed) {
  copy_text(text_,
            homed ? "no homing needed" : "not homed: positions assumed at the park pose; run home");
}

void HomingSequence::start(double x, double speed, MessageText& t) {
  homed_ = false;
  start_x_ = x;
  step_ = Step::seeking;
  t << "homing: all drives toward -x at ";
  t.fixed(speed * 1000.0, 1) << " mm/s until the home references";
  copy_text(text_, t.view());
}

HomingSequence::Seek HomingSequence::seek(bool found, double x, bool at_boundary, double travel,
                                          const HomeReferences& home) {
  if (found) {
    step_ = Step::settling;
    copy_text(text_, "homing: all references found, settling");
    return Seek::found;
  }
  const double gone = std::abs(x - start_x_);
  const bool failed = at_boundary || gone > travel;
  if (!failed) return Seek::searching;
  MessageText t;
  t << "homing failed: no home reference on drive(s)";
  home.name_missing(t);
  t << " within ";
  t.fixed(at_boundary ? gone : travel, 3)
      << " m of travel" << (at_boundary ? " (workspace boundary)" : "") << "; not homed";
  end(t.view());
  return Seek::failed;
}

void HomingSequence::to_safe_pose(std::string_view text) {
  step_ = Step::to_safe_pose;
  copy_text(text_, text);
}

void HomingSequence::end(std::string_view text) {
  step_ = Step::idle;
  copy_text(text_, text);
}

void HomingSequence::encoder_lost(int drive) {
  homed_ = false;
  MessageText t;
  t << "not homed: the encoder of drive " << (drive + 1) << " was lost; run home";
  copy_text(text_, t.view());
}

void HomingSequence::fill_status(StatusSnapshot& st) const {
  st.homed = homed_;
  st.homing = static_cast<std::uint8_t>(step_);
  std::memcpy(st.homing_text, text_, sizeof st.homing_text);
}

}  // namespace archi
