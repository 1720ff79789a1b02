#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>

#include "archi/program/parse_program.hpp"
#include "archi/program/program_source.hpp"

namespace archi {
namespace {

constexpr std::uintmax_t kMaxProgramBytes = 16u * 1024u * 1024u;

ProgramError file_error(const std::filesystem::path& file, const std::string& what) {
  return ProgramError{0, 0, "cannot read the program '" + file.string() + "': " + what};
}

/// The file open for reading, or why it cannot be; `size` its length in bytes.
ProgramResult<std::ifstream> open_program(const std::filesystem::path& file, std::uintmax_t& size) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(status))
    return file_error(file, "no such file; check the path");
  if (!std::filesystem::is_regular_file(status))
    return file_error(file, "it is not a regular file; give the path of a .ngc program");
  size = std::filesystem::file_size(file, ec);
  if (ec) return file_error(file, ec.message());
  std::ifstream in(file, std::ios::binary);
  if (!in)
    return file_error(file, std::generic_category().message(errno) + "; check its permissions");
  return in;
}

}  // namespace

ParsedProgram load_program(const std::filesystem::path& file) {
  std::uintmax_t size = 0;
  ProgramResult<std::ifstream> in = open_program(file, size);
  if (!in) return in.error();
  if (size > kMaxProgramBytes)
    return file_error(file,
                      "it is larger than 16 MiB, too large to load whole; check that it is the "
                      "right file (archi-ctl run reads a program of any length line by line)");
  std::string text((std::istreambuf_iterator<char>(in.value())), std::istreambuf_iterator<char>());
  if (in.value().bad()) return file_error(file, std::generic_category().message(errno));
  return parse_program(text);
}

BlockSource blocks_of(const Program& program) {
  return [&program, next = std::size_t{0}]() mutable -> ProgramResult<std::optional<Block>> {
    if (next == program.blocks.size()) return std::optional<Block>{};
    return std::optional<Block>{program.blocks[next++]};
  };
}

BlockSource blocks_from_text(std::string_view text) {
  struct Reading {
    std::string_view text;
    ProgramReader reader;
    std::size_t begin = 0;
    bool finished = false;
  };
  // Shared, as read_blocks' file: a copy of the source reads on from where it is.
  auto reading = std::make_shared<Reading>();
  reading->text = text;
  return [reading]() -> ProgramResult<std::optional<Block>> {
    Reading& r = *reading;
    // As parse_program splits the text: at each '\n' (read_line takes a '\r' before it), what
    // follows the last one a line of its own.
    while (!r.finished) {
      std::size_t end = r.text.find('\n', r.begin);
      if (end == std::string_view::npos) end = r.text.size();
      ProgramResult<std::optional<Block>> block =
          r.reader.read_line(r.text.substr(r.begin, end - r.begin));
      r.finished = end == r.text.size();
      r.begin = end + 1;
      if (!block || *block) return block;
    }
    if (auto e = r.reader.finish()) return *e;
    return std::optional<Block>{};
  };
}

ProgramResult<Program> all_blocks(const BlockSource& source) {
  Program program;
  for (;;) {
    ProgramResult<std::optional<Block>> b = source();
    if (!b) return b.error();
    if (!*b) return program;
    program.blocks.push_back(std::move(b).value().value());
  }
}

ProgramResult<BlockSource> read_blocks(const std::filesystem::path& file) {
  std::uintmax_t size = 0;
  ProgramResult<std::ifstream> opened = open_program(file, size);
  if (!opened) return opened.error();
  struct Reading {
    std::ifstream in;
    ProgramReader reader;
    std::string line;
    bool finished = false;
  };
  // Shared: a BlockSource is copyable, a stream is not.
  auto reading = std::make_shared<Reading>();
  reading->in = std::move(opened).value();
  return BlockSource([reading, file]() -> ProgramResult<std::optional<Block>> {
    Reading& r = *reading;
    while (!r.finished && std::getline(r.in, r.line)) {
      ProgramResult<std::optional<Block>> block = r.reader.read_line(r.line);
      if (!block || *block) return block;
    }
    if (r.in.bad()) return file_error(file, std::generic_category().message(errno));
    r.finished = true;
    if (auto e = r.reader.finish()) return *e;
    return std::optional<Block>{};
  });
}

}  // namespace archi
