#pragma once
// What the core's supervision is tuned with (not the machine's limits: those are in Machine).
#include <chrono>

#include "archi/model/pose.hpp"
#include "archi/protocol/core_state.hpp"
#include "archi/protocol/timeouts.hpp"
#include "archi/trajectory/jog.hpp"
#include "archi/trajectory/paper_move.hpp"

namespace archi {

/// How the core stops and watches; defaults are what an operator of ARCHI would expect.
struct CoreSettings {
  /// s without the commanding client's heartbeat while moving or jogging → controlled stop
  double console_timeout = std::chrono::duration<double>(kConsoleTimeout).count();
  double stop_timeout = 1.0;  ///< s: a controlled stop not at rest by then cuts the drives
  /// s between two ticks beyond which, with the drives on, the loop counts as stalled: the
  /// amplifiers held the last force meanwhile. Latches "loop stalled", controlled stop.
  /// Five periods by default; infinity: off.
  double stall_limit = 0.0025;
  double rest_speed = 0.005;         ///< m/s: nacelle speed below which it is at rest
  double rest_angular_speed = 0.05;  ///< rad/s
  double max_duration = 600.0;       ///< s: longest move or segment accepted
  /// s: the most motion one program may hold, so that its plan check stays bounded (with the
  /// planner's own time limit, kPlanCheckTimeLimit).
  double max_program_motion = 3600.0;
  double min_move_duration = 0.01;  ///< s: shortest move accepted
  JogLimits jog;                    ///< jog velocity and acceleration limits
  /// A jog stops this far (m, m, rad, along its velocity) short of the workspace boundary, so
  /// that the tracking error never takes the nacelle across it.
  Pose jog_margin{0.001, 0.001, 0.0017453292519943296};
  /// Use each tick's measured period as the controller's dt (hardware: the drives move in
  /// wall-clock time). false for the simulated plant, whose time advances one nominal period
  /// per write whatever the wall clock did: there the measured period would be an error.
  bool measured_period = true;
  /// Where the forward model starts looking at power-up (picks θ's turn and the assembly
  /// mode); a hardware machine would home instead. The paper's start pose by default.
  Pose pose_hint = kPaperMoveStart;
  /// false for drives with incremental encoders (--plant comedi, comedi-sim): the core starts
  /// "not homed" and accepts only drive-space jogs and `home` until homing has set the
  /// positions (MachineConfig::homing).
  bool start_homed = true;
  /// What the drives are, from how the core was started (--plant sim, comedi-sim, comedi; set
  /// with the backend in archi-rtcore's main): published as StatusSnapshot::plant_kind.
  /// Hardware unless said otherwise, where a mistake costs most.
  PlantKind plant = PlantKind::hardware;
};

}  // namespace archi
