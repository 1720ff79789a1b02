#pragma once
// How archi-ctl shows what the core says: status as text or JSON (telemetry as CSV is
// protocol/telemetry_csv.hpp).
#include <ostream>
#include <string>

#include "archi/protocol/status.hpp"

namespace archi {

/// "x 0.9500 m, y -0.5000 m, theta 90.00 deg": a pose (m, m, rad) as archi-ctl prints poses.
std::string pose_for_operator(const Vec3& pose);

void print_status(std::ostream& out, const StatusSnapshot& s);
void print_status_json(std::ostream& out, const StatusSnapshot& s);
/// The work offset table: each system's zero in machine coordinates, the active one marked.
void print_work_offsets(std::ostream& out, const StatusSnapshot& s);

}  // namespace archi
