#pragma once
// Telemetry as CSV, from one table of fields: what `archi-ctl record` and the console's
// recorder both write, so that a file from either reads the same. Lengths in metres, angles
// in degrees, tracking errors in millimetres and degrees, forces in newtons.
#include <span>
#include <string>
#include <string_view>

#include "archi/protocol/telemetry.hpp"

namespace archi {

/// One column: its header name (with its unit) and how a sample gives its value.
struct TelemetryField {
  std::string_view name;
  /// Appends the value (no separator) to `out`.
  void (*append)(std::string& out, const TelemetrySample& s);
};

/// Every column, in file order.
std::span<const TelemetryField> telemetry_fields();

/// The header line, without a newline.
std::string telemetry_csv_header();

/// Appends one row and a newline to `out` (numbers by std::to_chars: no locale, no
/// allocation once `out` has the capacity).
void append_telemetry_csv_row(std::string& out, const TelemetrySample& s);

}  // namespace archi
