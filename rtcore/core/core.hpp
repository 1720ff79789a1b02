#pragma once
// The real-time core's state machine and its tick (docs/design.md "Real-time core"):
//
//   read drives → commands → setpoint (hold, jog or trajectory) → CartesianController
//   (forward model, PD, force distribution, force limit) → supervision (faults, stops)
//   → write drives → telemetry and status
//
// States: disabled, enabled (holding), jogging, moving, stopping, fault. The core enforces
// the machine's limits whatever it is told: every move and program is plan-checked
// (workspace, drive speed, predicted force) before it starts, a jog stops short of the
// workspace boundary, the controller saturates drive forces, and a measured drive speed
// above the limit or a following error latches a fault.
#include <array>
#include <cstdint>

#include "archi/config/machine_config.hpp"
#include "archi/control/cartesian_controller.hpp"
#include "archi/plant/drive_io.hpp"
#include "archi/protocol/layout.hpp"
#include "archi/trajectory/jog.hpp"
#include "core_settings.hpp"
#include "fixed_text.hpp"
#include "log_ring.hpp"
#include "loop_statistics.hpp"
#include "planner.hpp"
#include "realtime.hpp"

namespace archi {

/// When one tick woke and how (CLOCK_MONOTONIC, ns).
struct TickTiming {
  std::int64_t wake_ns = 0;          ///< when the tick started
  std::int64_t wake_latency_ns = 0;  ///< wake_ns minus the grid instant it was due at
  std::int64_t period_ns = 0;        ///< since the previous tick's wake-up, 0 on the first
  bool overrun = false;              ///< grid instants were missed before this one
};

inline constexpr int kProgramCapacity = 2048;  ///< segments in one program
inline constexpr int kCommandsPerTick = 8;     ///< commands read per tick at most

class Core {
 public:
  /// Everything is allocated here; tick() allocates nothing. The drives start disabled.
  Core(const MachineConfig& config, DriveIo& drives, SharedAreas shared, Planner& planner,
       LogRing& log, const CoreSettings& settings = CoreSettings{});

  /// Records what the real-time set-up achieved, for the status. Not real-time.
  void set_realtime(const RealtimeSetup& setup);

  /// One control tick. Real-time: no allocation, no lock, no blocking call.
  void tick(const TickTiming& timing);

  /// Drives off; the final status published. Call after the last tick.
  void shutdown();

  CoreState state() const { return state_; }
  FaultCode fault() const { return fault_; }
  std::uint64_t ticks() const { return tick_; }
  const LoopStatistics& statistics() const { return stats_; }
  const TelemetrySample& last_sample() const { return sample_; }
  bool realtime() const { return realtime_; }

 private:
  enum class StopReason : std::uint8_t { none, estop, console_lost, program_stop };
  /// Where this tick's setpoint comes from.
  enum class Source : std::uint8_t { measured, hold, jog, trajectory };

  /// A move or program being followed: segments, where along them, and the feed.
  struct Trajectory {
    const Segment* segments = nullptr;
    int count = 0;
    int index = 0;
    double t = 0.0;            ///< s into segments[index] (trajectory time)
    double feed = 1.0;         ///< current rate of trajectory time
    double feed_target = 1.0;
    bool program = false;
  };

  using Text = FixedText<119>;

  // Commands (core_commands.cpp).
  void read_commands();
  void handle(const Command& c);
  void reply(std::uint32_t sequence, bool accepted, RejectReason reason, std::string_view text);
  void take_plan_results();
  /// Hands a move or program to the planner thread, checked under the current strategy;
  /// rejects the command if the planner is busy. Real-time.
  bool submit_plan(PlanRequest request);
  bool reject_in_fault(const Command& c);
  void on_enable(const Command& c);
  void on_disable(const Command& c);
  void on_reset(const Command& c);
  void on_jog(const Command& c);
  void on_move(const Command& c);
  void on_program(const Command& c);
  void on_strategy(const Command& c);
  void on_gains(const Command& c);
  void on_feed(const Command& c);

  // Motion and supervision (core.cpp).
  void watch_client();
  void poll_estop();
  Setpoint advance(double dt);
  Setpoint advance_trajectory(double dt);
  Setpoint advance_jog(double dt);
  void supervise(const DriveReadout& in, double dt);
  void begin_stop(StopReason reason);
  void finish_stop();
  void latch(FaultCode fault, std::string_view text);
  void hold_at(const Pose& pose);
  bool at_rest() const;
  void log(std::string_view text);
  void publish(const TickTiming& timing, std::int64_t compute_ns);
  void publish_status();

  MachineConfig config_;
  CoreSettings settings_;
  DriveIo& drives_;
  SharedAreas shared_;
  Planner& planner_;
  LogRing& log_;
  CartesianController controller_;
  Jog jog_;

  CoreState state_ = CoreState::disabled;
  FaultCode fault_ = FaultCode::none;
  char fault_text_[120] = {};
  StopReason stop_reason_ = StopReason::none;
  double stop_started_ = 0.0;        ///< s, core time
  bool drives_enabled_ = false;
  bool realtime_ = false;
  char realtime_text_[120] = {};

  // Time.
  std::uint64_t tick_ = 0;
  std::int64_t start_ns_ = 0;
  double now_ = 0.0;                 ///< s since the first tick

  // Setpoint sources.
  Source source_ = Source::measured;
  std::int64_t now_ns_ = 0;          ///< this tick's wake-up, CLOCK_MONOTONIC
  Setpoint setpoint_;                ///< the one used this tick
  Pose hold_ = Pose::Zero();         ///< enabled: where the machine holds
  double jog_lease_end_ = 0.0;       ///< s, core time
  bool jog_at_boundary_ = false;
  Trajectory trajectory_;
  Segment move_segment_;
  std::array<Segment, kProgramCapacity> program_{};
  int program_count_ = 0;
  ProgramState program_state_ = ProgramState::empty;
  ControlSettings program_checked_with_;  ///< strategy and preload the commit was checked for
  double feed_override_ = 1.0;

  // Outstanding plan check.
  bool plan_pending_ = false;
  std::uint64_t plan_owner_token_ = 0;     ///< the holder that asked for it (replies go to it)
  std::uint32_t plan_owner_sequence_ = 0;
  Pose plan_from_ = Pose::Zero();

  // Measurements.
  ControlStep step_;
  DriveForces written_ = DriveForces::Zero();
  std::array<DrivePositions, 5> q_history_{};  ///< encoder positions of the last 5 ticks
  std::array<double, 5> dt_history_{};         ///< and the periods that ended at them (s)
  int q_count_ = 0;
  double rest_filter_speed_ = 0.0;     ///< low-passed nacelle speed (m/s)
  double rest_filter_angular_ = 0.0;   ///< rad/s

  // Client watch.
  std::uint64_t client_token_ = 0;  ///< the holder's connection token, 0 if none
  std::int32_t client_pid_ = 0;     ///< its pid as the kernel gave it to the core, 0 if unknown
  std::uint32_t client_version_ = kProtocolVersion;
  std::uint32_t rejected_client_version_ = 0;
  std::uint64_t client_beat_ = 0;               ///< the holder's heartbeat counter, last seen
  std::int64_t client_beat_changed_ns_ = 0;     ///< core clock when it last changed
  std::uint64_t estop_seen_ = 0;
  bool console_lost_reported_ = false;

  // Counters and published records.
  std::uint64_t accepted_ = 0;
  std::uint64_t rejected_ = 0;
  LoopStatistics stats_;
  TelemetrySample sample_;
  StatusSnapshot status_;
  bool status_dirty_ = true;
};

}  // namespace archi
