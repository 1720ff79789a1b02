#include "archi/program/program_error.hpp"

namespace archi {

std::string to_string(const ProgramError& error) {
  if (error.line <= 0) return error.message;
  return "line " + std::to_string(error.line) + ", column " + std::to_string(error.column) + ": " +
         error.message;
}

}  // namespace archi
