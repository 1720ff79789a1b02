#pragma once
// How archi-ctl shows what the core says: status as text or JSON (telemetry as CSV is
// protocol/telemetry_csv.hpp).
#include <ostream>

#include "archi/protocol/status.hpp"

namespace archi {

void print_status(std::ostream& out, const StatusSnapshot& s);
void print_status_json(std::ostream& out, const StatusSnapshot& s);
/// The work offset table: each system's zero in machine coordinates, the active one marked.
void print_work_offsets(std::ostream& out, const StatusSnapshot& s);

}  // namespace archi
