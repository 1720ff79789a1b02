#pragma once
// Building a short message in a fixed buffer, numbers by std::to_chars: how the real-time loop
// writes reply texts and log lines without allocating.
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "archi/protocol/wire.hpp"

namespace archi {

template <std::size_t N>
class FixedText {
 public:
  /// Real-time.
  FixedText& operator<<(std::string_view s) {
    for (char c : s) put(c);
    return *this;
  }
  FixedText& operator<<(const char* s) { return *this << std::string_view(s); }
  FixedText& operator<<(char c) {
    put(c);
    return *this;
  }
  FixedText& operator<<(std::int64_t v) {
    char buf[24];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return *this << std::string_view(buf, static_cast<std::size_t>(r.ptr - buf));
  }
  FixedText& operator<<(int v) { return *this << static_cast<std::int64_t>(v); }
  FixedText& operator<<(std::uint64_t v) {
    char buf[24];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return *this << std::string_view(buf, static_cast<std::size_t>(r.ptr - buf));
  }
  FixedText& operator<<(std::uint32_t v) { return *this << static_cast<std::uint64_t>(v); }
  /// A number with `decimals` digits after the point. Real-time.
  FixedText& fixed(double v, int decimals) {
    char buf[48];
    auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
    if (r.ec != std::errc{}) return *this << "?";
    return *this << std::string_view(buf, static_cast<std::size_t>(r.ptr - buf));
  }

  std::string_view view() const { return {text_, size_}; }

 private:
  void put(char c) {
    if (size_ < N) text_[size_++] = c;
  }
  char text_[N] = {};
  std::size_t size_ = 0;
};

/// A reply text, fault line or log line: what fits the wire's text fields.
using MessageText = FixedText<kTextCapacity - 1>;

}  // namespace archi
