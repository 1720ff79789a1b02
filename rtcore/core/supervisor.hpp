#pragma once
// The machine's limits, judged every tick with the drives on (docs/design.md "Real-time core"):
// the drive backend's fault, the forward model's pose, the workspace, the following error and
// the drive speeds measured over the encoder window; a loop stall; and whether the nacelle is
// at rest. The supervisor says what was breached; the core latches it and cuts the drives.
#include <array>

#include "archi/config/machine_config.hpp"
#include "archi/control/cartesian_controller.hpp"
#include "archi/plant/drive_io.hpp"
#include "archi/protocol/core_state.hpp"
#include "core_settings.hpp"
#include "fixed_text.hpp"

namespace archi {

class Supervisor {
 public:
  /// `config` and `settings` are kept by reference: they outlive the supervisor.
  Supervisor(const MachineConfig& config, const CoreSettings& settings);

  /// This tick's encoder positions `q` into the speed window, read `dt` s after the previous
  /// ones, and the measured velocity of `step` into the rest filter. Real-time.
  void observe(const DrivePositions& q, const ControlStep& step, double dt);

  /// The first limit this tick breaks, with the drives on: drive_fault, pose_lost, workspace,
  /// following_error or drive_overspeed, and `why` says what and by how much; none if all
  /// hold. `degraded_drive` (0..3, −1: none) is the drive a degraded stop runs without: its
  /// failure alone and its encoder's speed are not judged. Real-time.
  FaultCode check(const DriveReadout& in, const ControlStep& step, int degraded_drive,
                  MessageText& why) const;

  /// loop_stalled if `gap` (s between two ticks, the drives on) is above the stall limit, and
  /// `why` says by how much; none otherwise. Real-time.
  FaultCode check_gap(double gap, MessageText& why) const;

  /// The speed window starts again (after a late tick, at enable, after homing):
  /// speeds are
  /// judged once it is full of readings of one kind. Real-time.
  void restart_speed_window() { q_count_ = 0; }
  /// The same, every reading in it now `q` (positions redefined by homing). Real-time.
  void restart_speed_window(const DrivePositions& q);

  /// The nacelle's low-passed speeds are below the rest thresholds.
  [[nodiscard]] bool at_rest() const;
  /// The encoder positions last observed.
  [[nodiscard]] const DrivePositions& position() const { return q_history_[0]; }

 private:
  const MachineConfig& config_;
  const CoreSettings& settings_;
  std::array<DrivePositions, 5> q_history_{};  ///< encoder positions of the last 5 ticks
  std::array<double, 5> dt_history_{};         ///< and the periods that ended at them (s)
  int q_count_ = 0;
  double rest_filter_speed_ = 0.0;    ///< low-passed nacelle speed (m/s)
  double rest_filter_angular_ = 0.0;  ///< rad/s
};

}  // namespace archi
