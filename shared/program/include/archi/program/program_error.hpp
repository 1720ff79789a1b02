#pragma once
// What is wrong with a machining program, and where. Programs are user input: their errors
// come back as values, never as exceptions.
#include <string>
#include <utility>
#include <variant>

namespace archi {

/// One error in a program: where it is and what to write instead.
struct ProgramError {
  int line = 0;    ///< 1-based line of the program text; 0: not a line (the file, the options)
  int column = 0;  ///< 1-based column in characters (UTF-8 code points); 0 with line 0
  std::string message;
};

/// "line 12, column 5: <message>", or the message alone when the error is not on a line.
std::string to_string(const ProgramError& error);

/// Either a value or the error that prevented it (std::expected is C++23).
template <class T>
class ProgramResult {
 public:
  ProgramResult(T value) : v_(std::move(value)) {}             // NOLINT: implicit by design
  ProgramResult(ProgramError error) : v_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return ok(); }

  /// The value; throws std::bad_variant_access when there is an error (a caller's bug).
  const T& value() const& { return std::get<T>(v_); }
  T& value() & { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  const T* operator->() const { return &value(); }
  const T& operator*() const& { return value(); }

  /// The error; throws std::bad_variant_access when there is none.
  const ProgramError& error() const { return std::get<ProgramError>(v_); }

 private:
  std::variant<T, ProgramError> v_;
};

}  // namespace archi
