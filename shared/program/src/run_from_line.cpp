#include "archi/program/run_from_line.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "archi/program/plan_program.hpp"

namespace archi {
namespace {

constexpr double kMmPerMetre = 1000.0;

/// A refused line, as a whole (column 1).
ProgramError refusal(int line, const std::string& message) {
  return ProgramError{line, 1, "cannot run the program from this line: " + message};
}

/// The first block after index `from` that moves the machine, or none.
const Block* next_move(const Program& program, std::size_t from) {
  for (std::size_t k = from; k < program.blocks.size(); ++k)
    if (program.blocks[k].moves()) return &program.blocks[k];
  return nullptr;
}

/// A mode block on the chosen line that turns the work coordinates `from` into `to`: selects
/// to's system, and gives the G92 shift to's value by naming the coordinates `start` (the
/// machine pose, where the nacelle is) has in that frame.
Block work_coordinates(const Block& chosen, const WorkOffsets& from, const WorkOffsets& to,
                       const Pose& start) {
  Block b;
  b.line = chosen.line;
  b.column = chosen.column;
  b.work_system = to.active;
  if (to.g92 == from.g92) return b;
  if (to.g92 == Vec3{}) {
    b.shift = WorkShift::cancel;
    return b;
  }
  b.shift = WorkShift::set;
  const Pose named = start - to.shift();
  b.x_mm = Word{named.x() * kMmPerMetre, chosen.column};
  b.y_mm = Word{named.y() * kMmPerMetre, chosen.column};
  b.c_deg = Word{degrees(named.z()), chosen.column};
  return b;
}

/// An absolute G0 to `to` (program coordinates: m, m, rad), written as the operator would
/// (mm, degrees).
Block approach(const Block& chosen, const Pose& to) {
  Block b;
  b.line = chosen.line;
  b.column = chosen.column;
  b.motion = Motion::rapid;
  b.distance = Distance::absolute;
  b.x_mm = Word{to.x() * kMmPerMetre, chosen.column};
  b.y_mm = Word{to.y() * kMmPerMetre, chosen.column};
  b.c_deg = Word{degrees(to.z()), chosen.column};
  b.feed_mm_per_min = chosen.feed_mm_per_min;
  return b;
}

}  // namespace

ProgramResult<ProgramFromLine> program_from_line(const Program& program, int line,
                                                 const Pose& start, const WorkOffsets& offsets) {
  if (program.blocks.empty()) return refusal(line, "the program is empty");
  const Block& last = program.blocks.back();
  if (line < 1)
    return refusal(line, "lines are numbered from 1; the program's first block is on line " +
                             std::to_string(program.blocks.front().line));
  const auto it = std::find_if(program.blocks.begin(), program.blocks.end(),
                               [&](const Block& b) { return b.line >= line; });
  if (it == program.blocks.end())
    return refusal(line, last.program_end
                             ? "it is after the program's end (M2/M30 on line " +
                                   std::to_string(last.line) + "); nothing runs from there"
                             : "the program's last block is on line " + std::to_string(last.line));
  const auto index = static_cast<std::size_t>(it - program.blocks.begin());
  if (it->line != line) {
    const Block* next = next_move(program, index);
    return refusal(line, next ? "it holds no block (a comment or a blank line); the next line "
                                "that moves is line " +
                                    std::to_string(next->line)
                              : "it holds no block (a comment or a blank line), and no line "
                                "after it moves");
  }
  if (it->program_end && !it->moves())
    return refusal(line, "it is the program's end (M2/M30): nothing runs from it");

  Program before;
  before.blocks.assign(program.blocks.begin(), it);
  ProgramPlanning unlimited;
  unlimited.max_segments = std::numeric_limits<std::size_t>::max();
  unlimited.work_offsets = offsets;
  const PlannedProgram reached = plan_program(before, start, unlimited);
  if (!reached) return reached.error();
  const WorkOffsets& frame = reached->work_offsets;

  ProgramFromLine from;
  from.line_start = reached->end;
  std::vector<Block>& blocks = from.program.blocks;
  blocks.reserve(program.blocks.size() - index + 2);
  blocks.push_back(work_coordinates(*it, offsets, frame, start));
  blocks.push_back(approach(*it, reached->end - frame.shift()));
  blocks.insert(blocks.end(), it, program.blocks.end());
  return from;
}

}  // namespace archi
