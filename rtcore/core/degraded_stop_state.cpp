#include "degraded_stop_state.hpp"

#include <bit>
#include <cmath>

namespace archi {

namespace {

/// "1, 3, 4": the drives the stop runs on.
void list_drives_but(int failed, MessageText& t) {
  for (int i = 0, n = 0; i < kDrives; ++i)
    if (i != failed) t << (n++ ? ", " : "") << (i + 1);
}

}  // namespace

void DegradedStopState::describe_failure(const DriveReadout& in, MessageText& t) {
  if (std::popcount(in.failed_drives) == 1) {
    const int d = std::countr_zero(static_cast<unsigned>(in.failed_drives));
    t << "drive " << (d + 1) << ((in.encoder_lost >> d) & 1u ? " encoder lost" : " amplifier fault")
      << " (bits " << in.faults << ")";
  } else {
    t << "drive backend fault (bits " << in.faults << ")";
  }
}

void DegradedStopState::explain_refusal(const ThreeDriveStop& stop, int failed,
                                        double min_conditioning, double force_limit,
                                        MessageText& why) {
  why << "no degraded stop: ";
  if (stop.past_checked_end) {
    why << "it would run past the streamed program's checked segments";
  } else if (stop.min_conditioning < min_conditioning) {
    why << "drives ";
    list_drives_but(failed, why);
    why << " poorly conditioned (|k" << (failed + 1) << "| ";
    why.fixed(stop.min_conditioning, 3) << " < ";
    why.fixed(min_conditioning, 2) << ")";
  } else {
    why << "would need ";
    why.fixed(stop.peak_force, 0) << " N (limit ";
    why.fixed(force_limit, 0) << " N)";
  }
}

void DegradedStopState::begin(int failed, double ramp_rate, std::string_view what,
                              const ThreeDriveStop& stop, MessageText& t) {
  drive_ = failed;
  ramp_rate_ = ramp_rate;
  travel_ = 0.0;
  what_ = MessageText{};
  what_ << what;
  t << what << ": degraded stop on drives ";
  list_drives_but(failed, t);
  t << " (|k" << (failed + 1) << "| >= ";
  t.fixed(stop.min_conditioning, 2) << ", ";
  t.fixed(stop.peak_force, 0) << " N)";
}

void DegradedStopState::add_travel(const PoseRate& velocity, double dt) {
  travel_ += std::hypot(velocity.x(), velocity.y()) * dt;
}

void DegradedStopState::end_text(bool rested, double seconds, MessageText& t) const {
  t << what_.view() << "; degraded stop on drives ";
  list_drives_but(drive_, t);
  t << (rested ? ": at rest after " : ": not at rest in time, cut after ");
  t.fixed(travel_ * 1e3, 1) << " mm in ";
  t.fixed(seconds, 3) << " s";
}

}  // namespace archi
