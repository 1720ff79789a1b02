#include "archi/protocol/telemetry_csv.hpp"

#include <array>
#include <charconv>

namespace archi {

namespace {

void put(std::string& out, double v) {
  char buf[32];
  // Nine significant digits: micrometres on metres, millinewtons on hundreds of newtons.
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9);
  out.append(buf, r.ptr);
}

template <typename Int>
void put_int(std::string& out, Int v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

using S = TelemetrySample;
using F = TelemetryField;

// Written out rather than generated, so that each column reads as what it is.
constexpr std::array kFields{
    F{"tick", [](std::string& o, const S& s) { put_int(o, s.tick); }},
    F{"time_s", [](std::string& o, const S& s) { put(o, s.time); }},
    F{"x_d_m", [](std::string& o, const S& s) { put(o, s.desired[0]); }},
    F{"y_d_m", [](std::string& o, const S& s) { put(o, s.desired[1]); }},
    F{"theta_d_deg", [](std::string& o, const S& s) { put(o, degrees(s.desired[2])); }},
    F{"x_m", [](std::string& o, const S& s) { put(o, s.measured[0]); }},
    F{"y_m", [](std::string& o, const S& s) { put(o, s.measured[1]); }},
    F{"theta_deg", [](std::string& o, const S& s) { put(o, degrees(s.measured[2])); }},
    F{"err_x_mm", [](std::string& o, const S& s) { put(o, s.error[0] * 1000.0); }},
    F{"err_y_mm", [](std::string& o, const S& s) { put(o, s.error[1] * 1000.0); }},
    F{"err_theta_deg", [](std::string& o, const S& s) { put(o, degrees(s.error[2])); }},
    F{"q1_m", [](std::string& o, const S& s) { put(o, s.drive_position[0]); }},
    F{"q2_m", [](std::string& o, const S& s) { put(o, s.drive_position[1]); }},
    F{"q3_m", [](std::string& o, const S& s) { put(o, s.drive_position[2]); }},
    F{"q4_m", [](std::string& o, const S& s) { put(o, s.drive_position[3]); }},
    F{"f1_N", [](std::string& o, const S& s) { put(o, s.drive_force[0]); }},
    F{"f2_N", [](std::string& o, const S& s) { put(o, s.drive_force[1]); }},
    F{"f3_N", [](std::string& o, const S& s) { put(o, s.drive_force[2]); }},
    F{"f4_N", [](std::string& o, const S& s) { put(o, s.drive_force[3]); }},
    F{"fx_N", [](std::string& o, const S& s) { put(o, s.wrench[0]); }},
    F{"fy_N", [](std::string& o, const S& s) { put(o, s.wrench[1]); }},
    F{"mz_Nm", [](std::string& o, const S& s) { put(o, s.wrench[2]); }},
    F{"lambda_N", [](std::string& o, const S& s) { put(o, s.internal_force); }},
    F{"feed", [](std::string& o, const S& s) { put(o, s.feed); }},
    F{"state", [](std::string& o, const S& s) { o += state_name(s.state); }},
    F{"fault", [](std::string& o, const S& s) { o += fault_name(s.fault); }},
    F{"strategy", [](std::string& o, const S& s) { o += strategy_name(s.strategy); }},
    F{"program_line", [](std::string& o, const S& s) { put_int(o, s.program_line); }},
    F{"flags", [](std::string& o, const S& s) { put_int(o, s.flags); }},
    F{"wake_latency_us", [](std::string& o, const S& s) { put(o, s.wake_latency_ns / 1000.0); }},
    F{"compute_us", [](std::string& o, const S& s) { put(o, s.compute_ns / 1000.0); }},
};

}  // namespace

std::span<const TelemetryField> telemetry_fields() { return kFields; }

std::string telemetry_csv_header() {
  std::string out;
  for (const TelemetryField& f : kFields) {
    if (!out.empty()) out += ',';
    out += f.name;
  }
  return out;
}

void append_telemetry_csv_row(std::string& out, const TelemetrySample& s) {
  bool first = true;
  for (const TelemetryField& f : kFields) {
    if (!first) out += ',';
    first = false;
    f.append(out, s);
  }
  out += '\n';
}

}  // namespace archi
