#pragma once
// Console → core: one fixed-size record per command, and the core's answer to it. The core
// validates every field before anything changes; a rejected command changes nothing.
#include <cstdint>
#include <string_view>

#include "archi/distribution/force_distribution.hpp"
#include "archi/protocol/wire.hpp"
#include "archi/protocol/work_offsets.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi {

enum class CommandKind : std::uint16_t {
  enable = 1,               ///< drives on, hold the current pose (from disabled)
  disable = 2,              ///< drives off (at rest, not in fault)
  estop = 3,                ///< controlled stop from any state, then drives off; latches `estop`
  reset = 4,                ///< clears a latched fault (only at rest); the core goes to disabled
  jog = 5,                  ///< `velocity` for `lease` seconds; renew before it runs out
  move = 6,                 ///< to `pose` in `duration` with `profile`, from the current setpoint
  program_begin = 7,        ///< forget the loaded program and start loading a new one
  program_segment = 8,      ///< append `segment` (also while a streamed program runs)
  program_commit = 9,       ///< check the segments sent since the last commit (workspace,
                            ///< speed, force); the first makes the program ready to start.
                            ///< `value` 1: more segments follow (the program streams)
  program_start = 10,       ///< run the committed program (enabled, at its first segment's start)
  program_pause = 11,       ///< decelerate along the path to rest (feed to 0)
  program_resume = 12,      ///< accelerate back to the feed override
  program_stop = 13,        ///< decelerate along the path to rest, then hold; program stays ready
  feed_override = 14,       ///< `value` in [0, 1.5]: the rate at which trajectories are followed
  select_strategy = 15,     ///< `strategy` and `value` = preload P (N, two-arm strategy only)
  set_gains = 16,           ///< `kp`, `kd` (not while moving or jogging)
  ping = 17,                ///< answered at once, changes nothing: the command round trip
  home = 18,                ///< run the homing sequence (enabled, at rest): search the home
                            ///< switches, set the positions, move to the safe pose
  set_work_offset = 19,     ///< `work_system` (1..6: G54..G59, 0: G92) := `work_offset`; at rest
  select_work_offset = 20,  ///< `work_system` (1..6) becomes the active one; at rest
  single_block = 21,        ///< `value` 1: a program pauses at the end of each block; 0: runs on
};

/// Segments the core holds of a program (a power of two). A longer program streams: its first
/// kProgramCapacity segments are committed with more to follow, and further batches are sent
/// and committed while it runs, as the running segment frees slots (protocol/program_feed.hpp).
/// A move or fastest move, which is not streamed, holds at most this many.
inline constexpr std::size_t kProgramCapacity = 8192;
static_assert((kProgramCapacity & (kProgramCapacity - 1)) == 0, "a ring of a power of two");

/// A segment on the wire (trajectory/segment.hpp's Segment, without Eigen members).
struct WireSegment {
  SegmentKind kind = SegmentKind::line;
  Profile profile = Profile::sine_ramp;
  std::int8_t direction = 1;       ///< arc: +1 counter-clockwise, −1 clockwise
  Spindle spindle = Spindle::off;  ///< over this segment (M3 / M5)
  std::int32_t source_line = -1;   ///< program line it came from, −1 for none
  Vec3 start{};                    ///< m, m, rad
  Vec3 end{};                      ///< m, m, rad
  std::array<double, 2> center{};  ///< arc centre (m)
  std::array<double, 4> law{};     ///< path law: rate, acceleration in; rate, acceleration out
  std::array<double, 2> theta{};   ///< θ law: bend in, bend out (rad; segment.hpp ThetaLaw)
  double spindle_rpm = 0.0;        ///< S in force (rpm)
  double duration = 0.0;           ///< s (last: a record cut short loses it and is refused)
};
WireSegment to_wire(const Segment& s);
Segment from_wire(const WireSegment& s);

/// One command. Only the fields its kind names are read; the others should stay zero.
struct Command {
  std::uint32_t sequence = 0;  ///< set by CoreClient::send; the reply echoes it
  std::uint32_t checksum = 0;  ///< set by CoreClient::send: FNV-1a of the record
  CommandKind kind = CommandKind::enable;
  Profile profile = Profile::sine_ramp;  ///< move
  std::uint8_t reserved = 0;
  Strategy strategy = Strategy::min_infinity;  ///< select_strategy
  Vec3 pose{};            ///< move: target (m, m, rad; θ unlimited, not wrapped)
  Vec3 velocity{};        ///< jog: nacelle velocity (m/s, m/s, rad/s)
  double duration = 0.0;  ///< move: s
  double lease = 0.0;     ///< jog: s the velocity holds unless renewed (≤ kMaxJogLease)
  double value = 0.0;     ///< select_strategy: preload P (N); feed_override: ratio in [0, 1.5]
  Vec3 kp{};              ///< set_gains: N/m, N/m, N·m/rad
  Vec3 kd{};              ///< set_gains: N·s/m, N·s/m, N·m·s/rad
  WireSegment segment{};  ///< program_segment
  Vec3 work_offset{};     ///< set_work_offset: m, m, rad (machine coordinates of the work zero)
  std::int32_t work_system = 0;  ///< set_work_offset, select_work_offset (work_offsets.hpp)
  std::uint32_t reserved2 = 0;

  static Command make(CommandKind kind);
  static Command jog(const PoseRate& velocity, double lease_s);
  static Command move(const Pose& target, double duration_s, Profile profile);
  static Command program_segment(const Segment& segment);
  /// `more`: the program goes on after these segments (a streamed program's batch).
  static Command program_commit(bool more);
  static Command feed_override(double ratio);
  static Command single_block(bool on);
  static Command select_strategy(Strategy strategy, double preload_N);
  static Command set_gains(const std::array<double, 3>& kp, const std::array<double, 3>& kd);
  static Command set_work_offset(int system, const Pose& offset);
  static Command select_work_offset(int system);
};

inline constexpr double kDefaultJogLease = 0.15;  ///< s
inline constexpr double kMaxJogLease = 0.5;       ///< s

/// FNV-1a over the record with its checksum field taken as zero.
std::uint32_t command_checksum(const Command& c);

std::string_view command_name(CommandKind k);  ///< "enable", "move", ...; "unknown" otherwise

/// Why a command was refused.
enum class RejectReason : std::uint16_t {
  none = 0,
  corrupt_record = 1,     ///< checksum does not match: the record was damaged
  unknown_command = 2,    ///< `kind` is not a CommandKind
  not_finite = 3,         ///< a NaN or infinite number in a field the command uses
  unknown_value = 4,      ///< an enum field (profile, strategy, segment kind) out of range
  out_of_range = 5,       ///< a duration, lease, gain, preload or ratio outside its bounds
  wrong_state = 6,        ///< not allowed in the current state (e.g. move while disabled)
  fault_latched = 7,      ///< a fault is latched: reset first
  not_at_rest = 8,        ///< reset or disable while the machine still moves
  workspace = 9,          ///< a target or a pose along the path outside the workspace
  drive_speed = 10,       ///< the motion needs a drive faster than the speed limit
  drive_force = 11,       ///< the motion needs a drive force above the force limit
  program_invalid = 12,   ///< program chain broken, empty, too long, or not loading
  version_mismatch = 13,  ///< the client announced another protocol version
  plan_cancelled = 14,    ///< the plan check was cancelled (a stop, or its time limit)
  shutting_down = 15,     ///< the core is stopping the machine to exit (SIGTERM, --duration)
  not_homed = 16,         ///< the positions are not referenced yet: home first (archi-ctl home)
};

std::string_view reject_reason_name(RejectReason r);  ///< "not finite", "workspace", ...

/// The core's answer to one command.
struct CommandReply {
  std::uint32_t sequence = 0;  ///< the command's sequence number
  bool accepted = false;
  std::uint8_t reserved = 0;
  RejectReason reason = RejectReason::none;
  char text[kTextCapacity] = {};  ///< what was wrong and what to do, NUL-terminated

  std::string_view message() const { return text_of(text); }
};

}  // namespace archi
