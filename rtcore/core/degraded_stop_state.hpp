#pragma once
// The degraded stop under way (docs/design.md "Stops and faults"): one drive failed while
// moving or jogging and the three others bring the nacelle to rest along its path. This keeps
// the drive the stop runs without, the feed ramp its check chose, how far the nacelle has come
// since the fault and what failed, and writes what the operator reads: why there is no such
// stop, its start, its end. Whether the three drives can hold the stop is degraded_stop.hpp's;
// Core decides when the stop starts and ends. Real-time: no allocation, no lock.
#include <cstdint>
#include <string_view>

#include "archi/model/pose.hpp"
#include "archi/plant/drive_io.hpp"
#include "degraded_stop.hpp"
#include "fixed_text.hpp"

namespace archi {

class DegradedStopState {
 public:
  /// "drive 2 amplifier fault (bits 2)", "drive 3 encoder lost (bits 8)", or with more than
  /// one drive failed "drive backend fault (bits 5)": what failed.
  static void describe_failure(const DriveReadout& in, MessageText& t);

  /// The stop at the normal feed ramp `rate` (1/s), or where the force limit alone stands in
  /// its way, at the first gentler ramp (a half, a quarter of it: at most four times the
  /// stop's time) that keeps within it; a gentler ramp goes further, so each is checked again
  /// (`check(r)`: the stop at ramp r). `chosen`: the ramp of the stop returned.
  template <class Check>
  static ThreeDriveStop choose_ramp(double rate, double min_conditioning, const Check& check,
                                    double& chosen) {
    ThreeDriveStop stop;
    for (const double fraction : kRampFractions) {
      chosen = fraction * rate;
      stop = check(chosen);
      // Only the force limit can be helped by a gentler ramp.
      if (stop.feasible || stop.min_conditioning < min_conditioning) break;
    }
    return stop;
  }

  /// "no degraded stop: drives 1, 3, 4 poorly conditioned (|k2| 0.120 < 0.25)": what stood in
  /// the way of the stop without drive `failed` that `stop` found not feasible.
  static void explain_refusal(const ThreeDriveStop& stop, int failed, double min_conditioning,
                              double force_limit, MessageText& why);

  /// The stop without drive `failed` (0..3) begins, `what` having failed, its feed ramping at
  /// `ramp_rate` (1/s), as `stop` checked it; `t` gets the fault's text ("<what>: degraded stop
  /// on drives 1, 3, 4 (|k2| >= 0.31, 612 N)").
  void begin(int failed, double ramp_rate, std::string_view what, const ThreeDriveStop& stop,
             MessageText& t);
  /// This tick's measured nacelle velocity, for the travel since the fault.
  void add_travel(const PoseRate& velocity, double dt);
  /// The stop is over after `seconds`, at rest (`rested`) or cut at the stop timeout: the text
  /// the fault keeps ("<what>; degraded stop on drives 1, 3, 4: at rest after 44.3 mm in
  /// 0.133 s").
  void end_text(bool rested, double seconds, MessageText& t) const;
  /// Back to four drives (reset).
  void clear() { drive_ = -1; }

  bool active() const { return drive_ >= 0; }
  int drive() const { return drive_; }  ///< the drive it runs without (0..3), −1: none
  /// The readout's failed drives are the one the stop runs without, alone: it goes on.
  bool same_failure(std::uint8_t failed_drives) const {
    return active() && failed_drives == (1u << drive_);
  }
  double ramp_rate() const { return ramp_rate_; }  ///< 1/s
  double travel() const { return travel_; }        ///< m of the nacelle since the fault
  std::string_view what() const { return what_.view(); }

 private:
  static constexpr double kRampFractions[] = {1.0, 0.5, 0.25};

  int drive_ = -1;
  double ramp_rate_ = 0.0;
  double travel_ = 0.0;
  MessageText what_;
};

}  // namespace archi
