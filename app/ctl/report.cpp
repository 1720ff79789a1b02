#include "report.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace archi {

namespace {

nlohmann::json pose_json(const Vec3& x) {
  return {{"x_m", x[0]}, {"y_m", x[1]}, {"theta_deg", degrees(x[2])}};
}

nlohmann::json latency_json(const LatencySummary& l) {
  return {{"p50_us", l.p50_us},
          {"p99_us", l.p99_us},
          {"p999_us", l.p999_us},
          {"max_us", l.max_us},
          {"mean_us", l.mean_us}};
}

nlohmann::json work_offsets_json(const StatusSnapshot& s) {
  const WorkOffsets& w = s.work_offsets;
  nlohmann::json j = {{"active", work_system_name(w.active)},
                      {"shift", pose_json(to_wire(w.shift()))},
                      {"text", s.work_offsets_message()}};
  for (int k = 1; k <= kWorkSystems; ++k)
    j[work_system_name(k)] = pose_json(w.system[static_cast<std::size_t>(k - 1)]);
  j[work_system_name(kG92Shift)] = pose_json(w.g92);
  return j;
}

void print_offset(std::ostream& out, const Vec3& v) {
  out << std::setprecision(6) << std::setw(12) << v[0] << " " << std::setw(12) << v[1] << " "
      << std::setprecision(4) << std::setw(12) << degrees(v[2]);
}

}  // namespace

void print_work_offsets(std::ostream& out, const StatusSnapshot& s) {
  const WorkOffsets& w = s.work_offsets;
  out << std::fixed << "work offsets: the machine coordinates of each work zero ("
      << s.work_offsets_message() << ")\n";
  out << "            x (m)        y (m)  theta (deg)\n";
  for (int k = 1; k <= kWorkSystems; ++k) {
    out << work_system_name(k) << (k == w.active ? " * " : "   ");
    print_offset(out, w.system[static_cast<std::size_t>(k - 1)]);
    out << (k == w.active ? "   active" : "") << "\n";
  }
  out << "G92   ";
  print_offset(out, w.g92);
  out << "   added to the active system\n";
}

std::string pose_for_operator(const Vec3& pose) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(4) << "x " << pose[0] << " m, y " << pose[1]
      << " m, theta " << std::setprecision(2) << degrees(pose[2]) << " deg";
  return out.str();
}

void print_status(std::ostream& out, const StatusSnapshot& s) {
  out << std::fixed;
  out << "core        pid " << s.core_pid << ", protocol " << s.protocol_version << ", up "
      << std::setprecision(1) << s.uptime << " s, tick " << s.tick << "\n";
  out << "state       " << state_name(s.state)
      << (s.drives_enabled ? " (drives on)" : " (drives off)") << "\n";
  out << "fault       " << fault_name(s.fault);
  if (s.fault != FaultCode::none) out << ": " << s.fault_message();
  out << "\n";
  out << "real-time   " << (s.realtime ? "yes" : "NO") << ": " << s.realtime_message() << "\n";
  out << "plant       " << plant_kind_name(s.plant_kind) << ": " << s.plant_name() << "\n";
  out << "homing      " << (s.homed ? "homed" : "NOT HOMED")
      << (s.homing != 0 ? " (homing in progress)" : "") << ": " << s.homing_message() << "\n";
  out << "pose        " << pose_for_operator(s.pose) << "\n";
  out << "setpoint    " << pose_for_operator(s.setpoint) << "\n";
  out << std::setprecision(1) << "forces      " << s.drive_force[0] << " " << s.drive_force[1]
      << " " << s.drive_force[2] << " " << s.drive_force[3] << " N\n";
  out << "strategy    " << strategy_name(s.strategy) << ", preload " << s.preload << " N, feed "
      << std::setprecision(0) << s.feed_override * 100.0 << " %";
  if (s.feed_limit < s.feed_override)
    out << " (this motion runs at most " << s.feed_limit * 100.0 << " %)";
  out << "\n";
  out << std::setprecision(0) << "gains       kp " << s.kp[0] << " " << s.kp[1] << " " << s.kp[2]
      << ", kd " << s.kd[0] << " " << s.kd[1] << " " << s.kd[2] << "\n";
  const Pose shift = s.work_offsets.shift();
  out << "work        " << work_system_name(s.work_offsets.active) << " active: program zero at "
      << pose_for_operator(to_wire(shift)) << " (with G92); " << s.work_offsets_message() << "\n";
  out << std::setprecision(0) << "spindle     "
      << (s.spindle_on ? "on (M3 S" + std::to_string(std::lround(s.spindle_rpm)) + ")" : "off")
      << "\n";
  out << "program     " << program_state_name(s.program) << ", " << s.program_segments
      << " segments";
  if (s.program_line >= 0) out << ", line " << s.program_line;
  out << "\n";
  out << std::setprecision(1) << "loop        " << s.loop.ticks << " ticks, " << s.loop.overruns
      << " overruns; wake-up p50 " << s.loop.wake_latency.p50_us << " p99 "
      << s.loop.wake_latency.p99_us << " p99.9 " << s.loop.wake_latency.p999_us << " max "
      << s.loop.wake_latency.max_us << " us; compute p99 " << s.loop.compute.p99_us << " max "
      << s.loop.compute.max_us << " us\n";
  out << "commands    " << s.commands_accepted << " accepted, " << s.commands_rejected
      << " rejected";
  if (s.client_pid != 0) out << "; channel held by pid " << s.client_pid;
  if (s.rejected_client_version != 0)
    out << "; refused a client of protocol " << s.rejected_client_version;
  out << "\n";
}

nlohmann::json status_json(const StatusSnapshot& s) {
  return {
      {"protocol_version", s.protocol_version},
      {"core_pid", s.core_pid},
      {"tick", s.tick},
      {"uptime_s", s.uptime},
      {"state", state_name(s.state)},
      {"drives_enabled", s.drives_enabled},
      {"fault", fault_name(s.fault)},
      {"fault_text", s.fault_message()},
      {"realtime", s.realtime},
      {"realtime_text", s.realtime_message()},
      {"plant", s.plant_name()},
      {"plant_kind", plant_kind_name(s.plant_kind)},
      {"homed", s.homed},
      {"homing", s.homing},
      {"homing_text", s.homing_message()},
      {"pose", pose_json(s.pose)},
      {"velocity",
       {{"x_mps", s.velocity[0]},
        {"y_mps", s.velocity[1]},
        {"theta_degps", degrees(s.velocity[2])}}},
      {"setpoint", pose_json(s.setpoint)},
      {"drive_force_N", s.drive_force},
      {"strategy", strategy_name(s.strategy)},
      {"preload_N", s.preload},
      {"kp", s.kp},
      {"kd", s.kd},
      {"feed_override", s.feed_override},
      {"feed_limit", s.feed_limit},
      {"program",
       {{"state", program_state_name(s.program)},
        {"segments", s.program_segments},
        {"segment", s.program_segment},
        {"line", s.program_line}}},
      {"loop",
       {{"ticks", s.loop.ticks},
        {"overruns", s.loop.overruns},
        {"period_mean_us", s.loop.period_mean_us},
        {"wake_latency", latency_json(s.loop.wake_latency)},
        {"compute", latency_json(s.loop.compute)}}},
      {"telemetry_published", s.telemetry_published},
      {"commands_accepted", s.commands_accepted},
      {"commands_rejected", s.commands_rejected},
      {"client_pid", s.client_pid},
      {"rejected_client_version", s.rejected_client_version},
      {"period_s", s.period},
      {"work_offsets", work_offsets_json(s)},
      {"spindle", {{"on", s.spindle_on}, {"rpm", s.spindle_rpm}}},
  };
}

void print_status_json(std::ostream& out, const StatusSnapshot& s) {
  out << status_json(s) << "\n";
}

}  // namespace archi
