#pragma once
// A parsed machining program: one block per program line that holds words, with the modal
// state (motion mode, distance mode, feed) already resolved, in the units the operator wrote
// (millimetres, degrees, mm/min, seconds). plan_program turns blocks into SI segments.
#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

#include "archi/trajectory/segment.hpp"

namespace archi {

/// A number an operator wrote after a letter, and the column of its letter.
struct Word {
  double value = 0.0;
  int column = 0;
};

/// The modal motion group (RS-274/NGC group 1).
enum class Motion : std::uint8_t {
  rapid = 0,                 ///< G0: straight line at the planner's rapid speed
  linear = 1,                ///< G1: straight line at the feed F
  arc_clockwise = 2,         ///< G2: arc in XY, clockwise seen from +Z
  arc_counterclockwise = 3,  ///< G3: arc in XY, counter-clockwise
};

/// G90 / G91: how X, Y and C are read. I and J are always incremental (from the arc's start).
enum class Distance : std::uint8_t { absolute = 0, incremental = 1 };

/// G61 / G64 (RS-274/NGC group 13): whether a feed move stops at its end or blends into the
/// next one. Modal; before either, the configured mode ([motion] in the configuration).
enum class PathControl : std::uint8_t {
  configured = 0,  ///< neither G61 nor G64 yet: ProgramPlanning::path decides
  exact_stop = 1,  ///< G61: every feed move ends at rest
  blend = 2,       ///< G64 [P]: corners blended within P mm of the programmed path
};

/// G92 / G92.1 on a line: the shift of the work coordinates (protocol/work_offsets.hpp).
enum class WorkShift : std::uint8_t {
  none = 0,
  set = 1,     ///< G92 X Y C: the current point gets the coordinates X, Y, C (always absolute)
  cancel = 2,  ///< G92.1: the shift back to zero
};

struct Block {
  int line = 0;                            ///< 1-based line of the program text
  int column = 0;                          ///< column of the block's first word
  std::optional<int> number;               ///< N word
  std::optional<Motion> motion;            ///< in force on this line (here or on an earlier line)
  int motion_column = 0;                   ///< column of this line's G0..G3; 0 when inherited
  Distance distance = Distance::absolute;  ///< in force on this line
  std::optional<Word> x_mm, y_mm, c_deg;   ///< target words present on this line
  std::optional<Word> i_mm, j_mm;          ///< arc centre, relative to the arc's start point
  std::optional<Word> r_mm;                ///< arc radius; negative: the arc longer than 180°
  std::optional<double> feed_mm_per_min;   ///< F in force (F is modal); none before the first F
  std::optional<Word> dwell_s;             ///< G4 P: dwell time
  PathControl path = PathControl::configured;  ///< G61 / G64 in force on this line
  std::optional<double> blend_tolerance_mm;    ///< G64 P in force (mm); none: the configured one
  bool program_end = false;                    ///< M2 or M30 (after this line's motion)
  std::optional<int> work_system;              ///< G54..G59 on this line (1..6); modal in the plan
  WorkShift shift = WorkShift::none;           ///< G92 (X, Y, C are its coordinates) or G92.1
  Spindle spindle = Spindle::off;              ///< in force on this line (M3 / M5 are modal)
  double spindle_rpm = 0.0;                    ///< S in force (modal), rpm

  /// The line moves the machine (or would, if the target differs from where it is).
  bool moves() const { return motion && shift == WorkShift::none && (x_mm || y_mm || c_deg); }
};

/// A program that parsed: every block checked on its own and against the modal state. What
/// depends on the start pose (arc geometry, incremental totals) is checked by plan_program.
struct Program {
  std::vector<Block> blocks;  ///< in line order

  /// The block of program line `line`, or nullptr where that line holds none.
  const Block* block_at(int line) const {
    const auto b = std::lower_bound(blocks.begin(), blocks.end(), line,
                                    [](const Block& block, int l) { return block.line < l; });
    return b != blocks.end() && b->line == line ? &*b : nullptr;
  }
};

}  // namespace archi
