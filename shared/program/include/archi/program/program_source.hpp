#pragma once
// A program's blocks one at a time, for planning it in windows (plan_in_windows.hpp): from a
// parsed Program, or from a file read and parsed line by line, which holds no more of it than
// the line it reads.
#include <filesystem>
#include <functional>
#include <optional>

#include "archi/program/block.hpp"
#include "archi/program/program_error.hpp"

namespace archi {

/// The program's next block in line order; none after its last; or the error that stops it.
using BlockSource = std::function<ProgramResult<std::optional<Block>>()>;

/// The blocks of `program`, which must outlive the source.
BlockSource blocks_of(const Program& program);

/// Every block `source` yields, held whole: the program as a Program, or the first error.
ProgramResult<Program> all_blocks(const BlockSource& source);

/// The blocks of a program file (.ngc) read one line at a time (ProgramReader): the checks of
/// load_program, without its size limit. An unreadable file is an error on line 0; after the
/// last line, what is wrong with the program as a whole (ProgramReader::finish).
ProgramResult<BlockSource> read_blocks(const std::filesystem::path& file);

}  // namespace archi
