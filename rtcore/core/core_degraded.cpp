// The degraded stop (docs/design.md "Stops and faults"): one drive failed while moving or
// jogging, and the three others bring the nacelle to rest along its path. Here: when it starts,
// goes on and ends; degraded_ (DegradedStopState) keeps it and writes its texts.
#include <bit>

#include "archi/model/jacobian.hpp"
#include "archi/model/three_drive_statics.hpp"
#include "core.hpp"

namespace archi {

void Core::watch_drives(double dt) {
  const DriveReadout& in = readout_;
  if (in.encoder_lost != 0 && homing_.homed()) {
    // Whatever that counter reads when it comes back, it missed the motion meanwhile.
    homing_.encoder_lost(std::countr_zero(unsigned{in.encoder_lost}));
    publisher_.status_changed();
  }
  if (in.ok || !states_.drives_enabled()) return;
  Text t;
  if (degraded_.active()) {
    if (degraded_.same_failure(in.failed_drives)) return;  // the stop goes on
    DegradedStopState::describe_failure(in, t);
    t << " during the degraded stop (" << degraded_.what() << "): drives cut";
    latch(FaultCode::drive_fault, t.view());
    return;
  }
  DegradedStopState::describe_failure(in, t);
  const bool moving = states_.state() == CoreState::moving || states_.state() == CoreState::jogging;
  if (moving && config_.safety.degraded_stop && std::popcount(in.failed_drives) == 1) {
    const int failed = std::countr_zero(static_cast<unsigned>(in.failed_drives));
    Text why;
    if (begin_degraded_stop(failed, t.view(), dt, why)) return;
    t << ": drives cut (" << why.view() << ")";
  } else if (moving && config_.safety.degraded_stop) {
    t << ": drives cut (no degraded stop: not one drive alone failed)";
  } else {
    t << ": drives cut";
  }
  latch(FaultCode::drive_fault, t.view());
}

bool Core::begin_degraded_stop(int failed, std::string_view what, double dt, Text& why) {
  const double least = config_.safety.degraded_min_conditioning;
  const auto jm = jacobian(config_.machine.geometry, step_.measured);
  const double here = jm && step_.pose_valid ? three_drive_conditioning(*jm, failed) : 0.0;
  ThreeDriveStop stop;
  double rate = 0.0;
  if (here >= least) {
    if (states_.state() == CoreState::jogging) {
      stop = check_jog_stop(config_.machine, failed, least, jog_.jog(), dt);
    } else {
      const TrajectoryFollower& tr = trajectory_;
      const auto check = [&](double r) {
        return check_trajectory_stop(config_.machine, failed, least, tr.segments, tr.count,
                                     tr.index, tr.t, tr.feed, r, tr.streaming);
      };
      stop = DegradedStopState::choose_ramp(config_.control.feed_ramp_rate(), least, check, rate);
    }
  } else {
    stop.feasible = false;
    stop.min_conditioning = here;
  }
  if (!stop.feasible) {
    DegradedStopState::explain_refusal(stop, failed, least, config_.machine.limits.drive_force,
                                       why);
    return false;
  }
  controller_.use_three_drives(failed);
  Text t;
  degraded_.begin(failed, rate, what, stop, t);
  log(t.view());
  begin_stop(StopReason::degraded, FaultCode::drive_fault, t.view());
  return true;
}

void Core::end_degraded_stop(bool rested) {
  Text t;
  degraded_.end_text(rested, clock_.now() - states_.stop_started(), t);
  states_.retell_fault(t.view());
  log(t.view());
}

}  // namespace archi
