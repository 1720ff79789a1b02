#include "line_words.hpp"

#include <charconv>
#include <cmath>
#include <string>
#include <system_error>

#include "archi/program/parse_program.hpp"

namespace archi::program_detail {
namespace {

constexpr std::string_view kLetters = "GMNXYCIJRFPTS";
constexpr std::string_view kLetterList = "the words are G, M, N, X, Y, C, I, J, R, F, P, S and T";

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_letter(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
char upper(char c) { return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c; }

std::string unknown_letter_message(char letter) {
  const std::string l(1, letter);
  switch (letter) {
    case 'Z':
      return "Z: ARCHI's parallel part has no Z; remove the Z words or post-process the program "
             "for a 2D machine";
    case 'A':
    case 'B':
      return l + ": the nacelle's rotary axis is C (degrees); write C instead of " + l;
    case 'K':
      return "K: arcs are in the XY plane; give their centre with I and J only";
    case 'E':
      return "E: unknown word; if it is an exponent, G-code has none: write 1000, not 1e3";
    case 'L':
      return "L: G10 L2 / L20 (setting work offsets from a program) is not supported; set them "
             "with archi-ctl offset or the console's Touch off, and select them with G54 to G59";
    case 'O':
      return "O: subroutines and loops (O-codes) are not supported; write the moves out";
    default:
      return "unknown word '" + l + "'; " + std::string(kLetterList);
  }
}

/// The character (a whole UTF-8 sequence) at `offset`, for messages.
std::string_view character_at(std::string_view line, std::size_t offset) {
  std::size_t end = offset + 1;
  while (end < line.size() && (static_cast<unsigned char>(line[end]) & 0xC0u) == 0x80u) ++end;
  return line.substr(offset, end - offset);
}

std::string unexpected_character_message(std::string_view line, std::size_t offset) {
  const char c = line[offset];
  const std::string shown = "'" + std::string(character_at(line, offset)) + "'";
  if (is_digit(c) || c == '-' || c == '+' || c == '.')
    return "number without a letter: write the letter it belongs to (X, Y, C, ...) before it";
  if (c == '#' || c == '[' || c == ']' || c == '=' || c == '*')
    return shown + ": parameters and expressions are not supported; write the number itself";
  if (c == '/') return "'/': block delete is not supported; remove the line or the '/'";
  if (c == ')') return "')' without '(': a comment starts with '(' and ends with ')'";
  return "unexpected character " + shown + "; " + std::string(kLetterList) +
         ", comments go in ( ) or after ;";
}

}  // namespace

int column_of(std::string_view line, std::size_t offset) {
  int column = 1;
  for (std::size_t i = 0; i < offset && i < line.size(); ++i)
    if ((static_cast<unsigned char>(line[i]) & 0xC0u) != 0x80u) ++column;
  return column;
}

ProgramResult<LineWords> read_words(std::string_view line, int line_number) {
  LineWords result;
  auto error = [&](std::size_t offset, std::string message) {
    return ProgramError{line_number, column_of(line, offset), std::move(message)};
  };
  std::size_t percent_at = std::string_view::npos;
  std::size_t pos = 0;
  while (pos < line.size()) {
    const char c = line[pos];
    if (is_blank(c)) {
      ++pos;
    } else if (c == '(') {
      const std::size_t close = line.find(')', pos + 1);
      if (close == std::string_view::npos)
        return error(pos, "comment not closed: end it with ')' on the same line");
      pos = close + 1;
    } else if (c == ';') {
      break;
    } else if (c == '%') {
      if (percent_at != std::string_view::npos) return error(pos, "'%' must be alone on its line");
      percent_at = pos;
      ++pos;
    } else if (is_letter(c)) {
      const char letter = upper(c);
      const std::size_t letter_at = pos;
      if (kLetters.find(letter) == std::string_view::npos)
        return error(letter_at, unknown_letter_message(letter));
      ++pos;
      while (pos < line.size() && is_blank(line[pos])) ++pos;
      const std::size_t start = pos;
      if (pos < line.size() && (line[pos] == '-' || line[pos] == '+')) ++pos;
      std::size_t digits = 0;
      while (pos < line.size() && is_digit(line[pos])) ++pos, ++digits;
      if (pos < line.size() && line[pos] == '.') {
        ++pos;
        while (pos < line.size() && is_digit(line[pos])) ++pos, ++digits;
      }
      const std::string name(1, letter);
      if (digits == 0)
        return error(letter_at, name + " needs a number after it, for example " + name + "10 or " +
                                    name + "-2.5");
      const std::string_view text = line.substr(start, pos - start);
      if (pos < line.size() && (line[pos] == '.' || line[pos] == ',')) {
        std::size_t bad_end = pos;
        while (bad_end < line.size() &&
               (is_digit(line[bad_end]) || line[bad_end] == '.' || line[bad_end] == ','))
          ++bad_end;
        return error(letter_at, name + std::string(line.substr(start, bad_end - start)) +
                                    " is not a number: write one decimal point, for example " +
                                    name + "12.5");
      }
      // from_chars takes no leading '+'.
      const std::string_view digits_text = text.front() == '+' ? text.substr(1) : text;
      double value = 0.0;
      const auto [end, ec] =
          std::from_chars(digits_text.data(), digits_text.data() + digits_text.size(), value);
      if (ec != std::errc() || end != digits_text.data() + digits_text.size() ||
          !std::isfinite(value) || std::abs(value) > kProgramValueLimit)
        return error(letter_at, name + std::string(text) +
                                    " is out of range: values must lie within ±1000000 (mm, "
                                    "degrees, mm/min, seconds); check the number");
      result.words.push_back(RawWord{letter, value, column_of(line, letter_at), text});
    } else {
      return error(pos, unexpected_character_message(line, pos));
    }
  }
  if (percent_at != std::string_view::npos) {
    if (!result.words.empty())
      return error(percent_at,
                   "'%' marks the start and the end of a program and must be alone "
                   "on its line; put the words on another line");
    result.percent = true;
  }
  return result;
}

}  // namespace archi::program_detail
