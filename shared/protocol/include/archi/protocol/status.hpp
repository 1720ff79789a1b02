#pragma once
// The core's status, copied whole under a seqlock (layout.hpp) a few tens of times a second.
#include <cstdint>

#include "archi/distribution/force_distribution.hpp"
#include "archi/protocol/core_state.hpp"
#include "archi/protocol/wire.hpp"
#include "archi/protocol/work_offsets.hpp"

namespace archi {

/// Percentiles of one loop quantity, from a 1 µs-bin histogram (values past its last bin
/// count as its upper edge; `max` is exact).
struct LatencySummary {
  double p50_us = 0.0;
  double p99_us = 0.0;
  double p999_us = 0.0;
  double max_us = 0.0;
  double mean_us = 0.0;
};

struct LoopSummary {
  std::uint64_t ticks = 0;      ///< ticks measured
  std::uint64_t overruns = 0;   ///< ticks that woke after their deadline (missed grid slots)
  LatencySummary wake_latency;  ///< wake-up time minus the grid instant
  LatencySummary compute;       ///< wake-up to end of the tick's work
  double period_mean_us = 0.0;  ///< measured wake-to-wake period
};

/// The drives' inputs as the backend last read them, bit i for drive i, each with whether it
/// is wired at all (a simulated plant wires none): for the operator's lamps.
struct DriveInputs {
  std::uint8_t amplifier_fault_wired = 0;
  std::uint8_t amplifier_fault = 0;  ///< the amplifier reports a fault
  std::uint8_t limit_wired = 0;
  std::uint8_t limit = 0;  ///< the limit switch is active
  std::uint8_t home_wired = 0;
  std::uint8_t home = 0;  ///< the home switch is active
  std::uint8_t encoder_fault_wired = 0;
  std::uint8_t encoder_lost = 0;  ///< the encoder's position cannot be trusted
  bool estop_chain_wired = false;
  bool estop_chain_open = false;  ///< power removed by the safety circuit
  std::uint8_t reserved[6] = {};
};

struct StatusSnapshot {
  std::uint32_t protocol_version = 0;
  std::int32_t core_pid = 0;
  std::uint64_t tick = 0;  ///< last tick number
  double uptime = 0.0;     ///< s since the core started
  CoreState state = CoreState::disabled;
  FaultCode fault = FaultCode::none;  ///< latched fault, none if clear
  bool realtime = false;              ///< SCHED_FIFO and mlockall both in force
  bool drives_enabled = false;
  char fault_text[kTextCapacity] = {};     ///< what happened, for the operator
  char realtime_text[kTextCapacity] = {};  ///< "SCHED_FIFO 80, memory locked, cpu 1" or why not
  char plant[48] = {};                     ///< DriveIo::name(): "simulated plant", ...
  /// What the core drives (archi-rtcore --plant): what the console's badge says, whatever the
  /// name above. Hardware unless the core says otherwise.
  PlantKind plant_kind = PlantKind::hardware;
  std::uint8_t reserved6[3] = {};
  Vec3 pose{};         ///< measured x (m, m, rad)
  Vec3 velocity{};     ///< measured ẋ (m/s, m/s, rad/s)
  Vec3 setpoint{};     ///< x_d (m, m, rad)
  Vec4 drive_force{};  ///< N
  Strategy strategy = Strategy::min_infinity;
  double preload = 0.0;        ///< N
  Vec3 kp{};                   ///< N/m, N/m, N·m/rad
  Vec3 kd{};                   ///< N·s/m, N·s/m, N·m·s/rad
  double feed_override = 1.0;  ///< ratio, what the operator asked for (0–1.5)
  /// The highest feed ratio the running (or the ready) motion's plan check covered: the
  /// core runs min(feed_override, feed_limit). 1 when there is no motion.
  double feed_limit = 1.0;
  Vec3 jog_max_velocity{};  ///< fastest jog accepted per axis (m/s, m/s, rad/s)
  ProgramState program = ProgramState::empty;
  bool single_block = false;  ///< a running program pauses at the end of each block
  bool program_more = false;  ///< the program streams: more segments are to come
  std::uint8_t reserved = 0;
  std::int32_t program_segments = 0;  ///< segments received since program_begin
  std::int32_t program_segment = -1;  ///< index of the running segment, −1 for none
  std::int32_t program_line = -1;     ///< its source line
  /// Of the segments received, those checked: a program runs to the end of these, and a
  /// streamed one holds there (starved) until the next batch is checked.
  std::int32_t program_checked = 0;
  /// Times the running program ran dry: the feed ramped down for want of segments, to a hold
  /// unless the next batch came first.
  std::uint32_t program_starved = 0;
  /// Segments the core holds (kProgramCapacity): a longer program streams.
  std::int32_t program_capacity = 0;
  std::int32_t reserved5 = 0;
  LoopSummary loop;
  std::uint64_t telemetry_published = 0;  ///< samples written since start
  std::uint64_t commands_accepted = 0;
  std::uint64_t commands_rejected = 0;
  std::int32_t client_pid = 0;                ///< holder of the command channel, 0 if none
  std::uint32_t rejected_client_version = 0;  ///< last hello with another version, 0 if none
  double period = 0.0;                        ///< s, the control period
  /// The drive positions are referenced (homed, or a plant that needs no homing). Not homed,
  /// the core accepts only drive-space jogs and `home`.
  bool homed = true;
  std::uint8_t homing = 0;  ///< 0 idle, 1 searching the switches, 2 settling, 3 to the safe pose
  std::uint8_t reserved2[6] = {};
  char homing_text[kTextCapacity] = {};  ///< the last homing result or why it stopped
  WorkOffsets work_offsets;              ///< the table and the active system
  /// Whether the table is kept across restarts, and where ("kept in /var/lib/archi/..."), or
  /// what went wrong with the state file and what to do.
  char work_offsets_text[kTextCapacity] = {};
  bool spindle_on = false;  ///< M3 in force in the running program (the output, where wired)
  std::uint8_t reserved4[7] = {};
  double spindle_rpm = 0.0;  ///< its S, 0 when off
  DriveInputs inputs;        ///< the e-stop chain and the drives' fault, limit and home inputs

  std::string_view homing_message() const { return text_of(homing_text); }

  std::string_view fault_message() const { return text_of(fault_text); }
  std::string_view realtime_message() const { return text_of(realtime_text); }
  std::string_view plant_name() const { return text_of(plant); }
  std::string_view work_offsets_message() const { return text_of(work_offsets_text); }
};

}  // namespace archi
