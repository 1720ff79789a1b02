#pragma once
// A program's blocks one at a time, for planning it in windows (plan_in_windows.hpp): from a
// parsed Program, or from a text or a file parsed line by line as the blocks are asked for,
// which holds no more of it than the line it reads.
#include <filesystem>
#include <functional>
#include <optional>
#include <string_view>

#include "archi/program/block.hpp"
#include "archi/program/program_error.hpp"

namespace archi {

/// The program's next block in line order; none after its last; or the error that stops it.
using BlockSource = std::function<ProgramResult<std::optional<Block>>()>;

/// The blocks of `program`, which must outlive the source.
BlockSource blocks_of(const Program& program);

/// The blocks of a program's `text`, which must outlive the source, parsed one line at a time
/// as the blocks are asked for: those of parse_program(text), the same errors on the same
/// lines, after the last line what is wrong with the program as a whole.
BlockSource blocks_from_text(std::string_view text);

/// Every block `source` yields, held whole: the program as a Program, or the first error.
ProgramResult<Program> all_blocks(const BlockSource& source);

/// The blocks of a program file (.ngc) read one line at a time (ProgramReader): the checks of
/// load_program, without its size limit. An unreadable file is an error on line 0; after the
/// last line, what is wrong with the program as a whole (ProgramReader::finish).
ProgramResult<BlockSource> read_blocks(const std::filesystem::path& file);

}  // namespace archi
