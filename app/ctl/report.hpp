#pragma once
// How archi-ctl shows what the core says: status as text or JSON, telemetry as CSV.
#include <ostream>
#include <span>

#include "archi/protocol/status.hpp"
#include "archi/protocol/telemetry.hpp"

namespace archi {

void print_status(std::ostream& out, const StatusSnapshot& s);
void print_status_json(std::ostream& out, const StatusSnapshot& s);

/// Telemetry as CSV: the header line, then one line per sample (write_telemetry_csv_rows,
/// any number of times); angles in degrees, lengths in metres.
void write_telemetry_csv_header(std::ostream& out);
void write_telemetry_csv_rows(std::ostream& out, std::span<const TelemetrySample> samples);

}  // namespace archi
