#pragma once
// Internal: one program line split into words (letter + number), comments removed.
#include <string_view>
#include <vector>

#include "archi/program/program_error.hpp"

namespace archi::program_detail {

struct RawWord {
  char letter = 0;  ///< upper case
  double value = 0.0;
  int column = 0;         ///< of the letter, 1-based, in characters
  std::string_view text;  ///< the number as written, for messages
};

struct LineWords {
  std::vector<RawWord> words;
  bool percent = false;  ///< a '%' line (program delimiter)
};

/// Splits `line` (without its newline) into words. `line_number` is 1-based.
ProgramResult<LineWords> read_words(std::string_view line, int line_number);

/// Column (1-based, in UTF-8 code points) of byte `offset` of `line`.
int column_of(std::string_view line, std::size_t offset);

}  // namespace archi::program_detail
