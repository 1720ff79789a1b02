#pragma once
// How archi-ctl shows what the core says: status as text or JSON, telemetry as CSV.
#include <ostream>
#include <span>

#include "archi/protocol/status.hpp"
#include "archi/protocol/telemetry.hpp"

namespace archi {

void print_status(std::ostream& out, const StatusSnapshot& s);
void print_status_json(std::ostream& out, const StatusSnapshot& s);

/// Header line, then one line per sample; angles in degrees, lengths in metres.
void write_telemetry_csv(std::ostream& out, std::span<const TelemetrySample> samples);

}  // namespace archi
