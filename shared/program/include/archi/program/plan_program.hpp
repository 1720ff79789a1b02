#pragma once
// From a parsed program to the chain of segments the real-time core runs (SI units: metres,
// radians, seconds). Every segment starts where the previous one ended.
//
// Feed moves with XY motion (G1, G2, G3) in a row under G64 (or the configured blend mode) are
// one run: continuous_path.hpp blends them, with the feed F · override held along the path
// wherever the acceleration and the blends allow. Everything else (G61 feed moves, rapids,
// rotations, dwells) starts and ends at rest, with `profile`: F and the rapid speed are its
// *peak* speed, the cruise of the sine-ramp law over the middle third of the move. A profile
// whose peak speed is k times its average speed moves a length l at peak speed v in
//   T = k · l / v,   k = 1.5 for the sine/ramp law (V = 1/(1 − a), a = 1/3), 1.875 for the
//   quintic (peak of 30τ² − 60τ³ + 30τ⁴ at τ = 1/2).
//   G1 with rotation only:   l = |Δθ|, v = F · override read as degrees per minute
//   G0:                      the slower of |Δxy| at rapid_speed and |Δθ| at rapid_turn_rate
//   G4 P:                    a zero-length line (start = end) lasting P seconds; P0 adds nothing
// The feed override scales feed moves only (G1, G2, G3), as on a CNC; rapids and dwells keep
// their time. A move that changes neither XY (by more than 1 nm) nor θ adds nothing.
//
// Arcs. `center` is the programmed centre; the radius at the end may differ from the one at
// the start by up to the tolerance below, and the path blends the radius from one to the other
// (as LinuxCNC and archi_motion's sample() do) to end exactly at `end`. A full circle has
// end = start in XY exactly: its sweep is a whole turn.
//
// Work offsets. Program coordinates are those of the work system in force (`work_offsets`:
// the core's table and active system until the program's G54..G59), shifted by G92; every
// segment is in machine coordinates: machine = program + system + G92 (work_offsets.hpp).
#include <cstddef>
#include <map>
#include <span>
#include <vector>

#include "archi/config/path_settings.hpp"
#include "archi/model/pose.hpp"
#include "archi/program/parse_program.hpp"
#include "archi/program/program_error.hpp"
#include "archi/protocol/command.hpp"
#include "archi/protocol/work_offsets.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi {

/// Segments plan_program may plan a program into: it holds them all (planning peaks near 2 kB
/// a segment), the core only kProgramCapacity at a time (the rest streams,
/// protocol/program_feed.hpp). Planned in windows (plan_in_windows.hpp, archi-ctl run) a
/// program has no such cap.
inline constexpr std::size_t kMaxPlannedSegments = std::size_t{1} << 22;

struct ProgramPlanning {
  double rapid_speed = 0.5;                        ///< m/s: peak speed of G0 in XY
  double rapid_turn_rate = 2.0 * kPi;              ///< rad/s: peak rate of θ in G0 (1 turn/s)
  Profile profile = Profile::sine_ramp;            ///< time law of every segment
  double feed_override = 1.0;                      ///< multiplies F (1.0 = 100 %), > 0
  std::size_t max_segments = kMaxPlannedSegments;  ///< refused beyond it
  PathSettings path;  ///< feed moves: blend or exact stop, tolerance, acceleration ([motion])
  /// Program line → factor (0, 1] on its F: where plan_within_limits slowed a line down.
  std::map<int, double> line_feed_scale;
  WorkOffsets work_offsets{};  ///< the core's table and active system (its status)
};

/// The motion of a program.
struct PlannedMotion {
  std::vector<Segment> segments;  ///< each with source_line set
  Pose end = Pose::Zero();        ///< where the program leaves the nacelle
  /// The work offsets in force at the program's end: the table it started with, its last
  /// G54..G59 and G92 shift.
  WorkOffsets work_offsets{};
  double duration() const;  ///< s, the sum of the segments'
};

using PlannedProgram = ProgramResult<PlannedMotion>;

/// An arc's radius at its end may differ from the one at its start by at most this much (mm)
/// and at most this fraction of the larger one. The absolute bound is that of archi_motion's
/// arc_segment (trajectory/path.hpp), so every arc planned here passes its checks.
inline constexpr double kArcRadiusTolerance_mm = 0.01;
inline constexpr double kArcRadiusTolerance_relative = 0.001;

/// Peak speed over average speed of a profile: the k of the durations above.
double peak_to_average_speed(Profile profile);

/// The planner between two blocks: what the blocks before leave behind.
struct PlanJunction {
  Pose at = Pose::Zero();  ///< machine pose the last move ends at (programmed, before blending)
  /// Where the program says the nacelle is, in program coordinates (G91 adds to it): `at`
  /// less the work offsets, within 1 nm (a shorter move adds no segment).
  Pose programmed = Pose::Zero();
  WorkOffsets work_offsets{};  ///< the table, with the program's G54..G59 and G92 in force
};

/// Before a program's first block: at `start` (machine coordinates) in `offsets`.
PlanJunction start_junction(const Pose& start, const WorkOffsets& offsets);

/// Some of a program's blocks, planned.
struct PlannedPart {
  PlannedMotion motion;
  /// Before each block planned and after the last (one more than the blocks): where to plan
  /// the rest from.
  std::vector<PlanJunction> junctions;
};

/// Plans `blocks` (consecutive blocks of a program) from `from`, at rest at both ends, as
/// plan_program plans them within the whole program: `from` replaces the start pose and
/// options.work_offsets. Up to the first M2 / M30.
ProgramResult<PlannedPart> plan_program_part(std::span<const Block> blocks,
                                             const PlanJunction& from,
                                             const ProgramPlanning& options);

/// Plans `program` from the nacelle pose `start`. Errors name the program line (line 0 for
/// invalid options or start pose).
PlannedProgram plan_program(const Program& program, const Pose& start,
                            const ProgramPlanning& options);

/// The same from a parse result: a parse error passes through unchanged.
PlannedProgram plan_program(const ParsedProgram& parsed, const Pose& start,
                            const ProgramPlanning& options);

}  // namespace archi
