#pragma once
// Running a program from a chosen line: the program that starts at that line, as the whole
// program would reach it, preceded by a rapid approach from where the nacelle is.
//
// Every block already carries the modal state in force on its line (motion mode, distance
// mode, feed: block.hpp), so what the earlier lines leave behind is only the position they
// reach: the earlier lines are planned from `start` (their incremental moves add to it) and
// their end becomes an absolute G0 X Y C block in front of the chosen line. Incremental (G91)
// lines and arcs (I J from the arc's start) from the chosen line on then plan exactly as in
// the whole program. The approach is a segment like any other: the core's plan check of the
// chain covers it.
//
// The earlier lines also leave a work coordinate system behind: their last G54..G59 and G92
// shift. A mode block in front of the approach selects that system and sets that shift
// (G92 at the start pose, or G92.1), so the approach and the lines after it are in the frame
// the whole program would be in.
//
// A program of any length is run from a line as it is read (blocks_from_line): the earlier
// lines are planned a part at a time, each from where the one before ended, and the blocks
// from the chosen line on are read only as they are asked for.
#include <cstddef>

#include "archi/model/pose.hpp"
#include "archi/program/block.hpp"
#include "archi/program/program_error.hpp"
#include "archi/program/program_source.hpp"
#include "archi/protocol/work_offsets.hpp"

namespace archi {

struct ProgramFromLine {
  /// The mode block, the approach, then the program's blocks from the chosen line on.
  Program program;
  /// Where the chosen line starts, in machine coordinates: the approach's end.
  Pose line_start = Pose::Zero();
};

/// The program from `line` (1-based, as the text numbers it) on, preceded by a G0 from
/// `start` (machine coordinates) to the pose the earlier lines reach from `start` in the work
/// coordinates `offsets` (the core's table and active system). The mode and approach blocks
/// carry the chosen line's number, so the approach is reported on that line. Refused, with
/// the line that could be chosen instead where there is one: a line outside the program, a
/// line without a block (comment, blank), the line of M2/M30 or any line after it, and
/// earlier lines that do not plan (their error, on its line).
ProgramResult<ProgramFromLine> program_from_line(const Program& program, int line,
                                                 const Pose& start, const WorkOffsets& offsets);

/// The earlier lines are planned in parts of this many blocks: what blocks_from_line holds.
inline constexpr std::size_t kEarlierLinesPart = 2048;

struct BlocksFromLine {
  /// The mode block, the approach, then the program's blocks from the chosen line on, read
  /// from the program's source as they are asked for.
  BlockSource blocks;
  Pose line_start = Pose::Zero();  ///< as ProgramFromLine::line_start
};

/// program_from_line of the program `source` yields, read up to the chosen line (and, for a
/// line without a block, on to the next line that moves); the earlier lines planned `part`
/// blocks at a time. The same refusals, on the same lines.
ProgramResult<BlocksFromLine> blocks_from_line(BlockSource source, int line, const Pose& start,
                                               const WorkOffsets& offsets,
                                               std::size_t part = kEarlierLinesPart);

}  // namespace archi
