#pragma once
// The real-time core's state machine and its tick (docs/design.md "Real-time core"):
//
//   read drives → commands → setpoint (hold, jog or trajectory) → CartesianController
//   (forward model, PD, force distribution, force limit) → supervision (faults, stops)
//   → write drives → telemetry and status
//
// The parts of the tick that can be judged alone are Core's members, each in its own header:
// StateMachine (the state, the fault latched, the controlled stop under way, drives on, the
// shutdown), CoreClock (the ticks, core time), Supervisor (limits, loop stall, at rest),
// ClientWatch (the command channel's holder, lost console, e-stop requests), JogMotion (the jog,
// its lease, the workspace boundary), TrajectoryFollower (a move or program and its feed),
// OperatorFeed (the feed override, single block), SpindleOutput (M3/M5 of the running segment),
// WorkOffsetKeeper (the work offsets, where they are kept), Publisher (telemetry and status),
// CommandGate (whether a command may take effect), PlanExchange (the plan checks on the
// planner thread), CommandReplies (the answers), HomeReferences (what a homing search has
// found), HomingSequence (the homing's step, homed or not), ProgramQueue (the program's
// segments, loaded, checked and streamed, and its state), DegradedStopState (the drive a
// degraded stop runs without, its ramp, its texts). Core orchestrates them: it reads the drives,
// picks the setpoint's source, moves the machine as the state machine's transitions and the
// plan checks' verdicts say, and writes the drives.
//
// States: disabled, enabled (holding), jogging, moving, stopping, fault. The core enforces
// the machine's limits whatever it is told: every move and program is plan-checked
// (workspace, drive speed, predicted force, also under any feed change) before it starts,
// and starts only in the context it was checked in (strategy, preload, gains, the client
// holding the channel); a jog stops short of the workspace boundary, the controller
// saturates drive forces, a final guard checks every force written, and a measured drive
// speed above the limit or a following error latches a fault. A loop stall with the drives
// on, an e-stop, a lost console and a shutdown are controlled stops along the path, then
// drives off (stop category 1).
#include <cstdint>

#include "archi/config/machine_config.hpp"
#include "archi/control/cartesian_controller.hpp"
#include "archi/plant/drive_io.hpp"
#include "archi/protocol/layout.hpp"
#include "client_watch.hpp"
#include "command_gate.hpp"
#include "command_replies.hpp"
#include "core_clock.hpp"
#include "core_settings.hpp"
#include "degraded_stop_state.hpp"
#include "fixed_text.hpp"
#include "home_references.hpp"
#include "homing_sequence.hpp"
#include "jog_motion.hpp"
#include "log_ring.hpp"
#include "loop_statistics.hpp"
#include "operator_feed.hpp"
#include "plan_exchange.hpp"
#include "planner.hpp"
#include "program_queue.hpp"
#include "publisher.hpp"
#include "realtime.hpp"
#include "segment_window.hpp"
#include "spindle_output.hpp"
#include "state_machine.hpp"
#include "supervisor.hpp"
#include "tick_timing.hpp"
#include "trajectory_follower.hpp"
#include "work_offset_keeper.hpp"

namespace archi {

inline constexpr int kCommandsPerTick = 8;  ///< commands read per tick at most

class Core {
 public:
  /// Everything is allocated here; tick() allocates nothing. The drives start disabled.
  Core(const MachineConfig& config, DriveIo& drives, SharedAreas shared, Planner& planner,
       LogRing& log, const CoreSettings& settings = CoreSettings{});

  /// Records what the real-time set-up achieved, for the status. Not real-time.
  void set_realtime(const RealtimeSetup& setup);

  /// The work offsets to start with, where changes are kept (none: held until exit) and the
  /// status line about them. Before the first tick. Not real-time.
  void keep_work_offsets(const WorkOffsets& table, WorkOffsetStore* store, std::string_view note);
  const WorkOffsets& work_offsets() const { return work_offsets_.table(); }

  /// One control tick. Real-time: no allocation, no lock, no blocking call.
  void tick(const TickTiming& timing);

  /// Starts the controlled stop before exit (`why`: "stop signal", "end of --duration"): a
  /// motion or jog decelerates along its path, then the drives go off at rest (or at the stop
  /// timeout); from now on only e-stop, disable and ping are accepted. Real-time.
  void begin_shutdown(std::string_view why);
  bool shutting_down() const { return states_.shutting_down(); }
  /// The shutdown's stop is over: drives off, machine at rest (or stop timeout).
  bool shutdown_complete() const { return states_.shutdown_complete(); }

  /// Drives off; the final status published. Call after the last tick.
  void shutdown();

  CoreState state() const { return states_.state(); }
  FaultCode fault() const { return states_.fault(); }
  std::uint64_t ticks() const { return clock_.tick(); }
  const LoopStatistics& statistics() const { return stats_; }
  const TelemetrySample& last_sample() const { return publisher_.last_sample(); }
  bool realtime() const { return realtime_; }

 private:
  /// Where this tick's setpoint comes from.
  enum class Source : std::uint8_t { measured, hold, jog, trajectory };

  /// The feed the operator asked for, within what the running motion's check covered.
  [[nodiscard]] double granted_feed() const { return feed_.granted(trajectory_.feed_limit); }

  using Text = MessageText;

  // Commands (core_commands.cpp): gate_ admits each one whole, then it takes effect here.
  void read_commands();
  void handle(const Command& c);
  /// The machine as gate_ judges a command against it. Real-time.
  [[nodiscard]] MachineView machine_view() const;
  /// Answers a command of the current holder. Real-time.
  void reply(std::uint32_t sequence, bool accepted, RejectReason reason, std::string_view text);
  void on_enable(const Command& c);
  void on_disable(const Command& c);
  void on_reset(const Command& c);
  void on_jog(const Command& c);
  /// Hands the move to the planner; it starts in take_plan_results. Real-time.
  void on_move(const Command& c);
  void on_program(const Command& c);
  /// Now (`a` proceeds: its text ends the reply), or after the rest of the motion is checked.
  void on_strategy(const Command& c, const Admission& a);
  void on_feed(const Command& c);
  void on_home(const Command& c);
  /// set_work_offset, select_work_offset: unloads a program planned with the old table.
  /// Real-time.
  void on_work_offset(const Command& c);

  // Plan checks (core_plans.cpp): what a verdict does, what a check is asked in.
  /// A verdict from the planner thread, acted on: a move starts, a program batch is taken or
  /// dropped, a strategy change is made or refused. Real-time.
  void take_plan_results();
  /// The verdict on the rest of the motion under a strategy asked for during it. Real-time.
  void finish_strategy_change(const PlanResult& r);
  /// Selects the strategy now (blended over strategy_blend_s); the reply's text, which `how`
  /// ends ("at rest", "during the move; ..."). Real-time.
  Text change_strategy(Strategy strategy, double preload, std::string_view how);
  /// A check asked for now: in the current context, under the current strategy and preload,
  /// from where the machine holds. Real-time.
  [[nodiscard]] PlanExchange::Asked asked_now() const;
  /// A stop came while a check is pending: its command is answered now, a program batch being
  /// checked is dropped, and the planner told to stop checking. Real-time.
  void cancel_plan(std::string_view why);
  [[nodiscard]] MotionContext context() const;

  // Motion and supervision (core.cpp).
  /// The homing sequence's step this tick (seek the switches, settle, set the positions,
  /// start the move to the safe pose). Real-time.
  void advance_homing();
  void end_homing(std::string_view text);
  void watch_client();
  void poll_estop();
  void watch_period(const TickTiming& timing);
  Setpoint advance(double dt);
  /// Follows `count` checked segments from their start, at the granted feed. Real-time.
  void start_trajectory(SegmentWindow segments, int count, bool program, double feed_limit);
  /// A streamed batch passed its check (program_ holds it): the program being followed may
  /// go on to its last checked segment, at most at `feed_limit`, and `more` follow. Real-time.
  void extend_program(double feed_limit, bool more);
  /// A program's run ended (at its end, stopped, or a fault): program_ says whether it stays
  /// ready; a streamed one is unloaded, which the log says. Real-time.
  void end_program_run();
  /// The feed's ramp rate this tick (1/s): the checked one, or lower so that a single block
  /// stop ends where its block ends. Starts that stop when it is due. Real-time.
  double feed_ramp_rate(double dt);
  Setpoint advance_trajectory(double dt);
  Setpoint advance_jog(double dt);
  void supervise(const DriveReadout& in, double dt);
  /// A drive fault with the drives on (core_degraded.cpp): starts the degraded stop where it
  /// can, goes on with it while the same drive alone has failed, cuts the drives otherwise.
  /// Before the controller's step, so that this tick's forces already leave the failed drive
  /// out. Real-time.
  void watch_drives(double dt);
  /// The degraded stop without drive `failed` (0..3), `what` having failed, if the three
  /// others can bring the nacelle to rest along its path (conditioned, within the force
  /// limit); otherwise false and `why` says what stood in the way. Real-time.
  bool begin_degraded_stop(int failed, std::string_view what, double dt, Text& why);
  /// The latched text once the degraded stop is over (at rest, or cut at the stop timeout).
  void end_degraded_stop(bool rested);
  /// A controlled stop for `reason`: estop latches its fault, program_stop ends holding,
  /// shutdown ends with the drives off. Cancels a pending plan check.
  void begin_stop(StopReason reason);
  /// A latching controlled stop: `fault` with `text` (unless a fault is already latched); the
  /// motion under way decelerates as states_ says. Real-time.
  void begin_stop(StopReason reason, FaultCode fault, std::string_view text);
  /// The stop is over, at rest (`rested`) or at the stop timeout: holding, or drives off.
  void finish_stop(bool rested = true);
  /// A hard fault (states_ judges which text stays): drives off now. Real-time.
  void latch(FaultCode fault, std::string_view text);
  void hold_at(const Pose& pose);
  /// The spindle of the running program's segment (spindle_), to the drives and the status.
  /// Real-time.
  void update_spindle();
  void log(std::string_view text);
  /// This tick's telemetry sample, and the status when due (publisher_). Real-time.
  void publish(const TickTiming& timing, std::int64_t compute_ns);
  /// The status's fields from the core's state and its parts'. Real-time.
  void fill_status(StatusSnapshot& st) const;

  MachineConfig config_;
  CoreSettings settings_;
  DriveIo& drives_;
  SharedAreas shared_;
  Planner& planner_;
  LogRing& log_;
  CartesianController controller_;
  Supervisor supervisor_;     ///< the limits, the loop's period, "at rest"
  ClientWatch client_watch_;  ///< the command channel's holder, its heartbeat, e-stop requests
  StateMachine states_;       ///< the state, the fault latched, the stop under way, drives on
  CoreClock clock_;           ///< the ticks, core time
  DriveReadout readout_;      ///< this tick's
  bool realtime_ = false;
  char realtime_text_[kTextCapacity] = {};

  // Setpoint sources.
  Source source_ = Source::measured;
  Setpoint setpoint_;              ///< the one used this tick
  Pose hold_ = Pose::Zero();       ///< enabled: where the machine holds
  JogMotion jog_;                  ///< the jog, its lease, the workspace boundary
  TrajectoryFollower trajectory_;  ///< the move or program being followed
  std::uint64_t motion_ = 0;       ///< counts the moves and programs started: which one runs
  Segment move_segment_;
  ProgramQueue program_;  ///< the program's segments, what is checked, its state
  OperatorFeed feed_;     ///< the feed override, single block

  // Homing: positions are home_.corrected(raw).
  using Homing = HomingSequence::Step;
  HomingSequence homing_;  ///< the sequence's step, homed or not, its status line
  DrivePositions raw_position_ = DrivePositions::Zero();  ///< this tick's, as the backend read it
  HomeReferences home_;  ///< the references found, the correction from raw positions

  DegradedStopState degraded_;  ///< the drive a degraded stop runs without, its ramp, its travel

  // Measurements.
  ControlStep step_;
  DriveForces written_ = DriveForces::Zero();

  SpindleOutput spindle_;          ///< on, its rpm
  WorkOffsetKeeper work_offsets_;  ///< the work coordinates, where they are kept

  // What is published, and the commands' parts.
  LoopStatistics stats_;
  Publisher publisher_;     ///< telemetry every tick, the status when due
  CommandReplies replies_;  ///< every reply, tagged with its holder's token, counted
  PlanExchange plans_;      ///< the outstanding plan check
  CommandGate gate_;        ///< whether a command may take effect
};

}  // namespace archi
