#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>

#include "archi/program/parse_program.hpp"

namespace archi {
namespace {

constexpr std::uintmax_t kMaxProgramBytes = 16u * 1024u * 1024u;

ProgramError file_error(const std::filesystem::path& file, const std::string& what) {
  return ProgramError{0, 0, "cannot read the program '" + file.string() + "': " + what};
}

}  // namespace

ParsedProgram load_program(const std::filesystem::path& file) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(status))
    return file_error(file, "no such file; check the path");
  if (!std::filesystem::is_regular_file(status))
    return file_error(file, "it is not a regular file; give the path of a .ngc program");
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) return file_error(file, ec.message());
  if (size > kMaxProgramBytes)
    return file_error(file,
                      "it is larger than 16 MiB, too large to be a program for this "
                      "machine; check that it is the right file");
  std::ifstream in(file, std::ios::binary);
  if (!in)
    return file_error(file, std::generic_category().message(errno) + "; check its permissions");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return file_error(file, std::generic_category().message(errno));
  return parse_program(text);
}

}  // namespace archi
