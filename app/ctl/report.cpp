#include "report.hpp"

#include <iomanip>
#include <string>

namespace archi {

namespace {

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"";
}

void pose_json(std::ostream& out, const Vec3& x) {
  out << "{\"x_m\": " << x[0] << ", \"y_m\": " << x[1] << ", \"theta_deg\": " << degrees(x[2]) << "}";
}

void latency_json(std::ostream& out, const LatencySummary& l) {
  out << "{\"p50_us\": " << l.p50_us << ", \"p99_us\": " << l.p99_us << ", \"p999_us\": " << l.p999_us
      << ", \"max_us\": " << l.max_us << ", \"mean_us\": " << l.mean_us << "}";
}

}  // namespace

void print_status(std::ostream& out, const StatusSnapshot& s) {
  out << std::fixed;
  out << "core        pid " << s.core_pid << ", protocol " << s.protocol_version << ", up "
      << std::setprecision(1) << s.uptime << " s, tick " << s.tick << "\n";
  out << "state       " << state_name(s.state) << (s.drives_enabled ? " (drives on)" : " (drives off)") << "\n";
  out << "fault       " << fault_name(s.fault);
  if (s.fault != FaultCode::none) out << ": " << s.fault_message();
  out << "\n";
  out << "real-time   " << (s.realtime ? "yes" : "NO") << ": " << s.realtime_message() << "\n";
  out << "plant       " << s.plant_name() << "\n";
  out << "homing      " << (s.homed ? "homed" : "NOT HOMED") << (s.homing != 0 ? " (homing in progress)" : "") << ": "
      << s.homing_message() << "\n";
  out << std::setprecision(4) << "pose        x " << s.pose[0] << " m, y " << s.pose[1] << " m, theta "
      << std::setprecision(2) << degrees(s.pose[2]) << " deg\n";
  out << std::setprecision(4) << "setpoint    x " << s.setpoint[0] << " m, y " << s.setpoint[1]
      << " m, theta " << std::setprecision(2) << degrees(s.setpoint[2]) << " deg\n";
  out << std::setprecision(1) << "forces      " << s.drive_force[0] << " " << s.drive_force[1] << " "
      << s.drive_force[2] << " " << s.drive_force[3] << " N\n";
  out << "strategy    " << strategy_name(s.strategy) << ", preload " << s.preload << " N, feed "
      << std::setprecision(0) << s.feed_override * 100.0 << " %\n";
  out << std::setprecision(0) << "gains       kp " << s.kp[0] << " " << s.kp[1] << " " << s.kp[2]
      << ", kd " << s.kd[0] << " " << s.kd[1] << " " << s.kd[2] << "\n";
  out << "program     " << program_state_name(s.program) << ", " << s.program_segments << " segments";
  if (s.program_line >= 0) out << ", line " << s.program_line;
  out << "\n";
  out << std::setprecision(1) << "loop        " << s.loop.ticks << " ticks, " << s.loop.overruns
      << " overruns; wake-up p50 " << s.loop.wake_latency.p50_us << " p99 " << s.loop.wake_latency.p99_us
      << " p99.9 " << s.loop.wake_latency.p999_us << " max " << s.loop.wake_latency.max_us
      << " us; compute p99 " << s.loop.compute.p99_us << " max " << s.loop.compute.max_us << " us\n";
  out << "commands    " << s.commands_accepted << " accepted, " << s.commands_rejected << " rejected";
  if (s.client_pid != 0) out << "; channel held by pid " << s.client_pid;
  if (s.rejected_client_version != 0) out << "; refused a client of protocol " << s.rejected_client_version;
  out << "\n";
}

void print_status_json(std::ostream& out, const StatusSnapshot& s) {
  out << std::setprecision(9);
  out << "{\"protocol_version\": " << s.protocol_version << ", \"core_pid\": " << s.core_pid
      << ", \"tick\": " << s.tick << ", \"uptime_s\": " << s.uptime
      << ", \"state\": " << json_string(state_name(s.state))
      << ", \"drives_enabled\": " << (s.drives_enabled ? "true" : "false")
      << ", \"fault\": " << json_string(fault_name(s.fault))
      << ", \"fault_text\": " << json_string(s.fault_message())
      << ", \"realtime\": " << (s.realtime ? "true" : "false")
      << ", \"realtime_text\": " << json_string(s.realtime_message())
      << ", \"plant\": " << json_string(s.plant_name())
      << ", \"homed\": " << (s.homed ? "true" : "false") << ", \"homing\": " << static_cast<int>(s.homing)
      << ", \"homing_text\": " << json_string(s.homing_message()) << ", \"pose\": ";
  pose_json(out, s.pose);
  out << ", \"velocity\": {\"x_mps\": " << s.velocity[0] << ", \"y_mps\": " << s.velocity[1]
      << ", \"theta_degps\": " << degrees(s.velocity[2]) << "}, \"setpoint\": ";
  pose_json(out, s.setpoint);
  out << ", \"drive_force_N\": [" << s.drive_force[0] << ", " << s.drive_force[1] << ", "
      << s.drive_force[2] << ", " << s.drive_force[3] << "]"
      << ", \"strategy\": " << json_string(strategy_name(s.strategy)) << ", \"preload_N\": " << s.preload
      << ", \"kp\": [" << s.kp[0] << ", " << s.kp[1] << ", " << s.kp[2] << "], \"kd\": [" << s.kd[0]
      << ", " << s.kd[1] << ", " << s.kd[2] << "], \"feed_override\": " << s.feed_override
      << ", \"program\": {\"state\": " << json_string(program_state_name(s.program))
      << ", \"segments\": " << s.program_segments << ", \"segment\": " << s.program_segment
      << ", \"line\": " << s.program_line << "}, \"loop\": {\"ticks\": " << s.loop.ticks
      << ", \"overruns\": " << s.loop.overruns << ", \"period_mean_us\": " << s.loop.period_mean_us
      << ", \"wake_latency\": ";
  latency_json(out, s.loop.wake_latency);
  out << ", \"compute\": ";
  latency_json(out, s.loop.compute);
  out << "}, \"telemetry_published\": " << s.telemetry_published
      << ", \"commands_accepted\": " << s.commands_accepted
      << ", \"commands_rejected\": " << s.commands_rejected << ", \"client_pid\": " << s.client_pid
      << ", \"rejected_client_version\": " << s.rejected_client_version << ", \"period_s\": " << s.period
      << "}\n";
}

void write_telemetry_csv_header(std::ostream& out) {
  out << "tick,time_s,x_d_m,y_d_m,theta_d_deg,x_m,y_m,theta_deg,err_x_mm,err_y_mm,err_theta_deg,"
         "q1_m,q2_m,q3_m,q4_m,f1_N,f2_N,f3_N,f4_N,fx_N,fy_N,mz_Nm,lambda_N,feed,state,fault,"
         "strategy,program_line,flags,wake_latency_us,compute_us\n";
}

void write_telemetry_csv_rows(std::ostream& out, std::span<const TelemetrySample> samples) {
  out << std::setprecision(9);
  for (const TelemetrySample& s : samples) {
    out << s.tick << ',' << s.time << ',' << s.desired[0] << ',' << s.desired[1] << ','
        << degrees(s.desired[2]) << ',' << s.measured[0] << ',' << s.measured[1] << ','
        << degrees(s.measured[2]) << ',' << s.error[0] * 1000.0 << ',' << s.error[1] * 1000.0 << ','
        << degrees(s.error[2]);
    for (double q : s.drive_position) out << ',' << q;
    for (double f : s.drive_force) out << ',' << f;
    out << ',' << s.wrench[0] << ',' << s.wrench[1] << ',' << s.wrench[2] << ',' << s.internal_force
        << ',' << s.feed << ',' << state_name(s.state) << ',' << fault_name(s.fault) << ','
        << strategy_name(s.strategy) << ',' << s.program_line << ',' << s.flags << ','
        << s.wake_latency_ns / 1000.0 << ',' << s.compute_ns / 1000.0 << '\n';
  }
}

}  // namespace archi
