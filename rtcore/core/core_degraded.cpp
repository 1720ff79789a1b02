// The degraded stop (docs/design.md "Stops and faults"): one drive failed while moving or
// jogging, and the three others bring the nacelle to rest along its path.
#include <bit>
#include <cmath>

#include "archi/model/jacobian.hpp"
#include "archi/model/three_drive_statics.hpp"
#include "core.hpp"
#include "degraded_stop.hpp"

namespace archi {

namespace {

/// Gentler feed ramps tried, as fractions of the normal one, when the three drives cannot hold
/// the normal ramp within the force limit: at most 4 times the stop's time.
constexpr double kRampFractions[] = {1.0, 0.5, 0.25};

void list_drives_but(int failed, MessageText& t) {
  for (int i = 0, n = 0; i < kDrives; ++i)
    if (i != failed) t << (n++ ? ", " : "") << (i + 1);
}

}  // namespace

void Core::describe_drive_failure(const DriveReadout& in, Text& t) const {
  if (std::popcount(in.failed_drives) == 1) {
    const int d = std::countr_zero(static_cast<unsigned>(in.failed_drives));
    t << "drive " << (d + 1) << ((in.encoder_lost >> d) & 1u ? " encoder lost" : " amplifier fault")
      << " (bits " << in.faults << ")";
  } else {
    t << "drive backend fault (bits " << in.faults << ")";
  }
}

void Core::watch_drives(double dt) {
  const DriveReadout& in = readout_;
  if (in.encoder_lost != 0 && homed_) {
    // Whatever that counter reads when it comes back, it missed the motion meanwhile.
    homed_ = false;
    Text t;
    t << "not homed: the encoder of drive " << (std::countr_zero(unsigned{in.encoder_lost}) + 1)
      << " was lost; run home";
    copy_text(homing_text_, t.view());
    publisher_.status_changed();
  }
  if (in.ok || !drives_enabled_) return;
  Text t;
  if (degraded_drive_ >= 0) {
    if (in.failed_drives == (1u << degraded_drive_)) return;  // the same failure: the stop goes on
    describe_drive_failure(in, t);
    t << " during the degraded stop (" << degraded_text_ << "): drives cut";
    latch(FaultCode::drive_fault, t.view());
    return;
  }
  describe_drive_failure(in, t);
  const bool moving = state_ == CoreState::moving || state_ == CoreState::jogging;
  if (moving && config_.safety.degraded_stop && std::popcount(in.failed_drives) == 1) {
    const int failed = std::countr_zero(static_cast<unsigned>(in.failed_drives));
    copy_text(degraded_text_, t.view());
    Text why;
    if (begin_degraded_stop(failed, dt, why)) return;
    t << ": drives cut (" << why.view() << ")";
  } else if (moving && config_.safety.degraded_stop) {
    t << ": drives cut (no degraded stop: not one drive alone failed)";
  } else {
    t << ": drives cut";
  }
  latch(FaultCode::drive_fault, t.view());
}

bool Core::begin_degraded_stop(int failed, double dt, Text& why) {
  const double least = config_.safety.degraded_min_conditioning;
  const auto jm = jacobian(config_.machine.geometry, step_.measured);
  const double here = jm && step_.pose_valid ? three_drive_conditioning(*jm, failed) : 0.0;
  ThreeDriveStop stop;
  double rate = 0.0;
  if (here >= least) {
    if (state_ == CoreState::jogging) {
      stop = check_jog_stop(config_.machine, failed, least, jog_, dt);
    } else {
      const TrajectoryFollower& tr = trajectory_;
      for (const double fraction : kRampFractions) {
        rate = fraction * config_.control.feed_ramp_rate();
        stop = check_trajectory_stop(config_.machine, failed, least, tr.segments, tr.count,
                                     tr.index, tr.t, tr.feed, rate, tr.streaming);
        // Only the force limit can be helped by a gentler ramp, which goes further.
        if (stop.feasible || stop.min_conditioning < least) break;
      }
    }
  } else {
    stop.feasible = false;
    stop.min_conditioning = here;
  }
  if (!stop.feasible) {
    why << "no degraded stop: ";
    if (stop.past_checked_end) {
      why << "it would run past the streamed program's checked segments";
    } else if (stop.min_conditioning < least) {
      why << "drives ";
      list_drives_but(failed, why);
      why << " poorly conditioned (|k" << (failed + 1) << "| ";
      why.fixed(stop.min_conditioning, 3) << " < ";
      why.fixed(least, 2) << ")";
    } else {
      why << "would need ";
      why.fixed(stop.peak_force, 0) << " N (limit ";
      why.fixed(config_.machine.limits.drive_force, 0) << " N)";
    }
    return false;
  }
  degraded_drive_ = failed;
  degraded_ramp_rate_ = rate;
  degraded_travel_ = 0.0;
  controller_.use_three_drives(failed);
  Text t;
  t << degraded_text_ << ": degraded stop on drives ";
  list_drives_but(failed, t);
  t << " (|k" << (failed + 1) << "| >= ";
  t.fixed(stop.min_conditioning, 2) << ", ";
  t.fixed(stop.peak_force, 0) << " N)";
  log(t.view());
  begin_stop(StopReason::degraded, FaultCode::drive_fault, t.view());
  return true;
}

void Core::end_degraded_stop(bool rested) {
  Text t;
  t << degraded_text_ << "; degraded stop on drives ";
  list_drives_but(degraded_drive_, t);
  t << (rested ? ": at rest after " : ": not at rest in time, cut after ");
  t.fixed(degraded_travel_ * 1e3, 1) << " mm in ";
  t.fixed(now_ - stop_started_, 3) << " s";
  copy_text(fault_text_, t.view());
  log(t.view());
}

}  // namespace archi
