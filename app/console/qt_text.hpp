#pragma once
// Text for Qt widgets: from the protocol and the libraries (UTF-8 std::string_view), and
// numbers as an operator reads them.
#include <QString>
#include <cmath>
#include <string_view>

namespace archi::console {

inline QString qt_text(std::string_view s) {
  return QString::fromUtf8(s.data(), static_cast<qsizetype>(s.size()));
}

/// `v` with `decimals` decimals, never "-0.0" for a value that rounds to zero.
inline QString fixed(double v, int decimals) {
  const double unit = std::pow(10.0, -decimals);
  if (std::abs(v) < unit / 2) v = 0.0;
  return QString::number(v, 'f', decimals);
}

}  // namespace archi::console
