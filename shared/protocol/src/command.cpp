#include "archi/protocol/command.hpp"

#include <cstring>

namespace archi {

WireSegment to_wire(const Segment& s) {
  WireSegment w;
  w.kind = s.kind;
  w.profile = s.profile;
  w.direction = s.direction;
  w.source_line = s.source_line;
  w.start = to_wire(s.start);
  w.end = to_wire(s.end);
  w.center = {s.center.x(), s.center.y()};
  w.duration = s.duration;
  w.law = {s.law.rate_in, s.law.acceleration_in, s.law.rate_out, s.law.acceleration_out};
  w.theta = {s.theta.bend_in, s.theta.bend_out};
  w.spindle = s.spindle;
  w.spindle_rpm = s.spindle_rpm;
  return w;
}

Segment from_wire(const WireSegment& w) {
  Segment s;
  s.kind = w.kind;
  s.profile = w.profile;
  s.direction = w.direction;
  s.source_line = w.source_line;
  s.start = from_wire(w.start);
  s.end = from_wire(w.end);
  s.center = Eigen::Vector2d(w.center[0], w.center[1]);
  s.duration = w.duration;
  s.law = {w.law[0], w.law[1], w.law[2], w.law[3]};
  s.theta = {w.theta[0], w.theta[1]};
  s.spindle = w.spindle;
  s.spindle_rpm = w.spindle_rpm;
  return s;
}

Command Command::make(CommandKind kind) {
  Command c;
  c.kind = kind;
  return c;
}

Command Command::jog(const PoseRate& velocity, double lease_s) {
  Command c = make(CommandKind::jog);
  c.velocity = to_wire(velocity);
  c.lease = lease_s;
  return c;
}

Command Command::move(const Pose& target, double duration_s, Profile profile) {
  Command c = make(CommandKind::move);
  c.pose = to_wire(target);
  c.duration = duration_s;
  c.profile = profile;
  return c;
}

Command Command::program_segment(const Segment& segment) {
  Command c = make(CommandKind::program_segment);
  c.segment = to_wire(segment);
  return c;
}

Command Command::program_commit(bool more) {
  Command c = make(CommandKind::program_commit);
  c.value = more ? 1.0 : 0.0;
  return c;
}

Command Command::feed_override(double ratio) {
  Command c = make(CommandKind::feed_override);
  c.value = ratio;
  return c;
}

Command Command::single_block(bool on) {
  Command c = make(CommandKind::single_block);
  c.value = on ? 1.0 : 0.0;
  return c;
}

Command Command::select_strategy(Strategy strategy, double preload_N) {
  Command c = make(CommandKind::select_strategy);
  c.strategy = strategy;
  c.value = preload_N;
  return c;
}

Command Command::set_gains(const std::array<double, 3>& kp, const std::array<double, 3>& kd) {
  Command c = make(CommandKind::set_gains);
  c.kp = kp;
  c.kd = kd;
  return c;
}

Command Command::set_work_offset(int system, const Pose& offset) {
  Command c = make(CommandKind::set_work_offset);
  c.work_system = system;
  c.work_offset = to_wire(offset);
  return c;
}

Command Command::select_work_offset(int system) {
  Command c = make(CommandKind::select_work_offset);
  c.work_system = system;
  return c;
}

std::uint32_t command_checksum(const Command& c) {
  Command copy = c;
  copy.checksum = 0;
  unsigned char bytes[sizeof(Command)];
  std::memcpy(bytes, &copy, sizeof(Command));
  std::uint32_t h = 2166136261u;  // FNV-1a, 32 bits
  for (unsigned char b : bytes) {
    h ^= b;
    h *= 16777619u;
  }
  return h;
}

std::string_view command_name(CommandKind k) {
  switch (k) {
    case CommandKind::enable:
      return "enable";
    case CommandKind::disable:
      return "disable";
    case CommandKind::estop:
      return "estop";
    case CommandKind::reset:
      return "reset";
    case CommandKind::jog:
      return "jog";
    case CommandKind::move:
      return "move";
    case CommandKind::program_begin:
      return "program_begin";
    case CommandKind::program_segment:
      return "program_segment";
    case CommandKind::program_commit:
      return "program_commit";
    case CommandKind::program_start:
      return "program_start";
    case CommandKind::program_pause:
      return "program_pause";
    case CommandKind::program_resume:
      return "program_resume";
    case CommandKind::program_stop:
      return "program_stop";
    case CommandKind::feed_override:
      return "feed_override";
    case CommandKind::select_strategy:
      return "select_strategy";
    case CommandKind::set_gains:
      return "set_gains";
    case CommandKind::ping:
      return "ping";
    case CommandKind::home:
      return "home";
    case CommandKind::set_work_offset:
      return "set_work_offset";
    case CommandKind::select_work_offset:
      return "select_work_offset";
    case CommandKind::single_block:
      return "single_block";
  }
  return "unknown";
}

std::string_view reject_reason_name(RejectReason r) {
  switch (r) {
    case RejectReason::none:
      return "none";
    case RejectReason::corrupt_record:
      return "corrupt record";
    case RejectReason::unknown_command:
      return "unknown command";
    case RejectReason::not_finite:
      return "not finite";
    case RejectReason::unknown_value:
      return "unknown value";
    case RejectReason::out_of_range:
      return "out of range";
    case RejectReason::wrong_state:
      return "wrong state";
    case RejectReason::fault_latched:
      return "fault latched";
    case RejectReason::not_at_rest:
      return "not at rest";
    case RejectReason::workspace:
      return "workspace";
    case RejectReason::drive_speed:
      return "drive speed";
    case RejectReason::drive_force:
      return "drive force";
    case RejectReason::program_invalid:
      return "program invalid";
    case RejectReason::version_mismatch:
      return "version mismatch";
    case RejectReason::plan_cancelled:
      return "plan check cancelled";
    case RejectReason::shutting_down:
      return "shutting down";
    case RejectReason::not_homed:
      return "not homed";
  }
  return "unknown";
}

}  // namespace archi
