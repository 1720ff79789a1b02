#include "archi/program/run_from_line.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <string>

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

/// An absolute G0 to `to` (m, m, rad), written as the operator would (mm, degrees).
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

ProgramResult<Program> program_from_line(const Program& program, int line, const Pose& start) {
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
  const PlannedProgram reached = plan_program(before, start, unlimited);
  if (!reached) return reached.error();

  Program from;
  from.blocks.reserve(program.blocks.size() - index + 1);
  from.blocks.push_back(approach(*it, reached->end));
  from.blocks.insert(from.blocks.end(), it, program.blocks.end());
  return from;
}

}  // namespace archi
