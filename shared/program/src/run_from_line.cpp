#include "archi/program/run_from_line.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <optional>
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

/// Where the earlier lines leave the machine: planned a part at a time, each from where the
/// one before ended, up to the first M2 / M30 (as plan_program plans them).
class EarlierLines {
 public:
  EarlierLines(const Pose& start, const WorkOffsets& offsets, std::size_t part)
      : reached_(start_junction(start, offsets)), part_(part) {
    unlimited_.max_segments = std::numeric_limits<std::size_t>::max();
    blocks_.reserve(part_);
  }

  /// The next earlier block; the error of the part it completes, if that does not plan.
  std::optional<ProgramError> add(const Block& b) {
    if (ended_) return std::nullopt;
    blocks_.push_back(b);
    ended_ = b.program_end;
    return blocks_.size() < part_ && !ended_ ? std::nullopt : plan();
  }

  /// Where they end: the pose and the work coordinates in force.
  ProgramResult<PlanJunction> reached() {
    if (std::optional<ProgramError> error = plan()) return *error;
    return reached_;
  }

 private:
  std::optional<ProgramError> plan() {
    if (blocks_.empty()) return std::nullopt;
    ProgramResult<PlannedPart> planned = plan_program_part(blocks_, reached_, unlimited_);
    if (!planned) return planned.error();
    reached_ = planned->junctions.back();
    blocks_.clear();
    return std::nullopt;
  }

  PlanJunction reached_;
  std::size_t part_;
  ProgramPlanning unlimited_;
  std::vector<Block> blocks_;
  bool ended_ = false;
};

/// The next block of `source` that moves the machine after `from`, or none (or the error).
ProgramResult<std::optional<Block>> next_move(BlockSource& source, const Block& from) {
  if (from.moves()) return std::optional<Block>(from);
  for (;;) {
    ProgramResult<std::optional<Block>> b = source();
    if (!b || !*b || (*b)->moves()) return b;
  }
}

}  // namespace

ProgramResult<BlocksFromLine> blocks_from_line(BlockSource source, int line, const Pose& start,
                                               const WorkOffsets& offsets, std::size_t part) {
  EarlierLines earlier(start, offsets, std::max<std::size_t>(part, 1));
  std::optional<Block> chosen;
  std::optional<int> first_line;
  int last_line = 0;       // of the last block before the chosen line
  bool last_ends = false;  // that block is an M2 / M30
  for (;;) {
    ProgramResult<std::optional<Block>> b = source();
    if (!b) return b.error();
    if (!*b) break;
    const Block& block = **b;
    if (!first_line) first_line = block.line;
    if (block.line >= line) {
      chosen = block;
      break;
    }
    if (std::optional<ProgramError> error = earlier.add(block)) return *error;
    last_line = block.line;
    last_ends = block.program_end;
  }
  if (!first_line) return refusal(line, "the program is empty");
  if (line < 1)
    return refusal(line, "lines are numbered from 1; the program's first block is on line " +
                             std::to_string(*first_line));
  if (!chosen)
    return refusal(line, last_ends
                             ? "it is after the program's end (M2/M30 on line " +
                                   std::to_string(last_line) + "); nothing runs from there"
                             : "the program's last block is on line " + std::to_string(last_line));
  if (chosen->line != line) {
    const ProgramResult<std::optional<Block>> next = next_move(source, *chosen);
    if (!next) return next.error();
    return refusal(line, *next ? "it holds no block (a comment or a blank line); the next line "
                                 "that moves is line " +
                                     std::to_string((*next)->line)
                               : "it holds no block (a comment or a blank line), and no line "
                                 "after it moves");
  }
  if (chosen->program_end && !chosen->moves())
    return refusal(line, "it is the program's end (M2/M30): nothing runs from it");

  const ProgramResult<PlanJunction> reached = earlier.reached();
  if (!reached) return reached.error();
  const WorkOffsets& frame = reached->work_offsets;
  std::vector<Block> ahead{work_coordinates(*chosen, offsets, frame, start),
                           approach(*chosen, reached->at - frame.shift()), *chosen};
  BlocksFromLine from;
  from.line_start = reached->at;
  from.blocks = [ahead = std::move(ahead), next = std::size_t{0},
                 source = std::move(source)]() mutable -> ProgramResult<std::optional<Block>> {
    if (next < ahead.size()) return std::optional<Block>(ahead[next++]);
    return source();
  };
  return from;
}

ProgramResult<ProgramFromLine> program_from_line(const Program& program, int line,
                                                 const Pose& start, const WorkOffsets& offsets) {
  ProgramResult<BlocksFromLine> from = blocks_from_line(blocks_of(program), line, start, offsets);
  if (!from) return from.error();
  BlocksFromLine& streamed = from.value();
  ProgramResult<Program> blocks = all_blocks(streamed.blocks);
  if (!blocks) return blocks.error();
  return ProgramFromLine{std::move(blocks).value(), streamed.line_start};
}

}  // namespace archi
