#include "command_gate.hpp"

#include <cmath>

#include "archi/model/workspace.hpp"
#include "command_check.hpp"

namespace archi {

namespace {

constexpr double kStartTolerance = 1.0e-4;  ///< m: a program must start where the machine holds
constexpr double kStartToleranceTheta = 1.0e-3;  ///< rad

using Verdict = Admission::Verdict;

/// Refuses for `reason`; the text follows. Real-time.
MessageText& refuse(Admission& a, RejectReason reason) {
  a.verdict = Verdict::refused;
  a.reason = reason;
  return a.text;
}

/// Accepted with nothing to do. Real-time.
void answer(Admission& a, std::string_view text) {
  a.verdict = Verdict::answered;
  a.text << text;
}

/// "cannot move while disabled: enable first". Real-time.
void refuse_while(Admission& a, std::string_view what, CoreState state) {
  refuse(a, RejectReason::wrong_state)
      << "cannot " << what << " while " << state_name(state)
      << (state == CoreState::disabled ? ": enable first" : ": wait until the machine is at rest");
}

bool refuse_in_fault(const MachineView& m, Admission& a) {
  if (m.fault == FaultCode::none) return false;
  refuse(a, RejectReason::fault_latched)
      << "fault latched (" << fault_name(m.fault) << "): reset it first, at rest";
  return true;
}

/// Refuses with not_homed if the positions are not referenced (wrong_state while homing).
bool refuse_not_homed(const MachineView& m, Admission& a) {
  if (m.homed && !m.homing) return false;
  if (m.homing)
    refuse(a, RejectReason::wrong_state) << "homing in progress: wait for it to end (or stop it)";
  else
    refuse(a, RejectReason::not_homed) << "not homed: only drive-space jogs (all drives together "
                                          "along x) and home are allowed; run home";
  return true;
}

bool program_running(const MachineView& m) {
  return m.program == ProgramState::running || m.program == ProgramState::paused;
}

}  // namespace

Admission CommandGate::admit(const Command& c, const MachineView& m) const {
  Admission a;
  if (command_checksum(c) != c.checksum) {
    refuse(a, RejectReason::corrupt_record)
        << "checksum mismatch: the record was damaged or written by another build; send it again";
    return a;
  }
  if (m.client_version != kProtocolVersion) {
    refuse(a, RejectReason::version_mismatch)
        << "this core speaks protocol version " << kProtocolVersion << ", the client announced "
        << m.client_version << ": use a client from the same build";
    return a;
  }
  MessageText why;
  if (const RejectReason r = check_fields(c, config_.machine, settings_, why);
      r != RejectReason::none) {
    refuse(a, r) << why.view();
    return a;
  }
  if (m.shutting_down && c.kind != CommandKind::estop && c.kind != CommandKind::disable &&
      c.kind != CommandKind::ping) {
    refuse(a, RejectReason::shutting_down)
        << "the core is stopping the machine to exit (stop signal or end of --duration); start it "
           "again";
    return a;
  }
  switch (c.kind) {
    case CommandKind::enable:
      admit_enable(m, a);
      break;
    case CommandKind::disable:
      if (m.state == CoreState::disabled || m.state == CoreState::fault)
        answer(a, "drives already off");
      else if (m.state != CoreState::enabled)
        refuse(a, RejectReason::not_at_rest)
            << "the machine is " << state_name(m.state) << ": stop it first (or e-stop)";
      break;
    case CommandKind::reset:
      if (m.fault == FaultCode::none)
        answer(a, "no fault latched");
      else if (m.state == CoreState::stopping || !m.at_rest)
        refuse(a, RejectReason::not_at_rest)
            << "the machine is still moving: reset once it is at rest";
      break;
    case CommandKind::jog:
      admit_jog(c, m, a);
      break;
    case CommandKind::move:
      if (refuse_in_fault(m, a) || refuse_not_homed(m, a)) break;
      if (m.state != CoreState::enabled)
        refuse_while(a, "move", m.state);
      else if (m.plan_pending)
        refuse(a, RejectReason::wrong_state) << "another plan check is in progress";
      else
        a.verdict = Verdict::check_plan;
      break;
    case CommandKind::program_begin:
    case CommandKind::program_segment:
    case CommandKind::program_commit:
    case CommandKind::program_start:
    case CommandKind::program_pause:
    case CommandKind::program_resume:
    case CommandKind::program_stop:
      admit_program(c, m, a);
      break;
    case CommandKind::select_strategy: {
      if (m.state == CoreState::stopping) {
        refuse(a, RejectReason::wrong_state) << "a controlled stop is in progress: change the "
                                                "strategy once the machine holds or is off";
        break;
      }
      if (m.plan_pending) {
        refuse(a, RejectReason::wrong_state)
            << "a plan check is in progress (a move, a program or a strategy change): change the "
               "strategy once that command is answered";
        break;
      }
      // The preload only means something to the two-arm strategy.
      const bool same = c.strategy == m.context.strategy &&
                        (c.strategy != Strategy::two_arm || c.value == m.context.preload);
      // At rest, holding or jogging: the motion to come is checked under the new strategy
      // when it is asked for; a jog's forces are limited by the controller. During a move or
      // a program: a new context, checked (the rest of the motion) before it is taken.
      if (same)
        a.text << "(unchanged)";
      else if (m.state == CoreState::moving)
        a.verdict = Verdict::check_plan;
      break;
    }
    case CommandKind::set_gains:
      if (m.state != CoreState::disabled && m.state != CoreState::enabled)
        refuse(a, RejectReason::wrong_state) << "change gains at rest (disabled or holding)";
      else if (m.plan_pending)
        refuse(a, RejectReason::wrong_state)
            << "a plan check is in progress: change the gains once that command is answered";
      break;
    case CommandKind::ping:
      answer(a, "pong");
      break;
    case CommandKind::home:
      admit_home(m, a);
      break;
    case CommandKind::set_work_offset:
    case CommandKind::select_work_offset:
      if (m.state == CoreState::moving || m.state == CoreState::stopping ||
          m.state == CoreState::jogging || program_running(m) || m.homing)
        refuse(a, RejectReason::wrong_state)
            << "the machine is " << state_name(m.state)
            << (program_running(m) ? " (a program runs)" : "") << ": change work offsets at rest";
      else if (m.plan_pending)
        refuse(a, RejectReason::wrong_state)
            << "a plan check is in progress: change work offsets once it is answered";
      break;
    case CommandKind::estop:
    case CommandKind::feed_override:
    case CommandKind::single_block:
      break;
  }
  return a;
}

void CommandGate::admit_enable(const MachineView& m, Admission& a) const {
  if (refuse_in_fault(m, a)) return;
  if (m.state != CoreState::disabled) {
    if (m.state == CoreState::stopping)
      refuse(a, RejectReason::wrong_state) << "a controlled stop is in progress";
    else
      answer(a, "drives already enabled");
    return;
  }
  if (!m.drives_ok) {
    refuse(a, RejectReason::wrong_state) << "the drives report a fault (bits " << m.drive_faults
                                         << "): clear it at the drives before enabling";
    return;
  }
  if (!m.pose_valid) {
    refuse(a, RejectReason::workspace)
        << "no pose from the encoders: check the drives before enabling";
    return;
  }
  const WorkspaceCheck here = check_workspace(config_.machine, m.measured);
  if (!here.ok()) {
    refuse(a, RejectReason::workspace) << "the machine is outside its workspace (";
    describe_violation(here, a.text);
    a.text << "): move it by hand before enabling";
  }
}

void CommandGate::admit_jog(const Command& c, const MachineView& m, Admission& a) const {
  if (refuse_in_fault(m, a)) return;
  if (m.homing) {
    refuse(a, RejectReason::wrong_state) << "homing in progress: wait for it to end (or stop it)";
    return;
  }
  const PoseRate v = from_wire(c.velocity);
  const double slow = config_.homing.jog_speed;
  if (!m.homed && (v.y() != 0.0 || v.z() != 0.0 || std::abs(v.x()) > slow)) {
    // Before homing the pose is an assumption: only the motion every drive shares (the same
    // speed on all four, a translation along x that no pose error changes) and slowly.
    refuse(a, RejectReason::not_homed)
        << "not homed: only drive-space jogs (x only, all drives together, at most ";
    a.text.fixed(slow * 1000.0, 0) << " mm/s) and home are allowed";
    return;
  }
  if (m.state != CoreState::enabled && m.state != CoreState::jogging)
    refuse_while(a, "jog", m.state);
}

void CommandGate::admit_program(const Command& c, const MachineView& m, Admission& a) const {
  const bool running = program_running(m);
  switch (c.kind) {
    case CommandKind::program_begin:
      if (running || m.plan_pending)
        refuse(a, RejectReason::wrong_state) << "a program is running or being checked";
      return;
    case CommandKind::program_segment: {
      const bool first_part = m.program == ProgramState::loading && !m.plan_pending;
      const bool streaming = m.program_more && (m.program == ProgramState::ready || running);
      if (!first_part && !streaming) {
        refuse(a, RejectReason::program_invalid)
            << (m.program == ProgramState::loading
                    ? "the program is being checked: wait for program_commit's answer"
                    : "no program being loaded or streaming: send program_begin first");
        return;
      }
      if (m.program_free_slots <= 0) {
        refuse(a, RejectReason::program_invalid)
            << "the core's program queue is full (" << static_cast<int>(kProgramCapacity)
            << " segments): send more as the running segment frees slots";
        return;
      }
      if (m.program_motion + c.segment.duration > settings_.max_program_motion) {
        refuse(a, RejectReason::program_invalid) << "a program commit holds at most ";
        a.text.fixed(settings_.max_program_motion, 0)
            << " s of motion (so that its check stays bounded): commit it in parts";
      }
      return;
    }
    case CommandKind::program_commit: {
      const bool first_part = m.program == ProgramState::loading;
      const bool batch = m.program_more && (m.program == ProgramState::ready || running);
      if (m.plan_pending)
        refuse(a, RejectReason::wrong_state)
            << "a plan check is in progress: commit once it is answered";
      else if (!first_part && !batch)
        refuse(a, RejectReason::program_invalid)
            << "no program being loaded: send program_begin first";
      else if (!first_part && m.program_count == m.program_checked)
        refuse(a, RejectReason::program_invalid)
            << "no segments since the last commit: send the next batch first";
      else
        a.verdict = Verdict::check_plan;
      return;
    }
    case CommandKind::program_start:
      if (refuse_not_homed(m, a) || refuse_in_fault(m, a)) return;
      if (m.program != ProgramState::ready) {
        refuse(a, RejectReason::program_invalid) << "no checked program: load and commit one first";
      } else if (m.plan_pending) {
        refuse(a, RejectReason::wrong_state) << "a plan check (a move or a strategy change) is in "
                                                "progress: start once it is answered";
      } else if (m.state != CoreState::enabled) {
        refuse(a, RejectReason::wrong_state)
            << "cannot start a program while " << state_name(m.state);
      } else if (m.context != m.program_context) {
        describe_change(m.program_context, m.context, refuse(a, RejectReason::program_invalid));
        a.text << " since the program was checked: load it again";
      } else if ((m.program_start.head<2>() - m.hold.head<2>()).norm() > kStartTolerance ||
                 std::abs(m.program_start.z() - m.hold.z()) > kStartToleranceTheta) {
        refuse(a, RejectReason::wrong_state) << "the program starts at ";
        pose_text(a.text, m.program_start);
        a.text << ", not where the machine holds: move there first";
      }
      return;
    case CommandKind::program_pause:
      if (m.program != ProgramState::running || m.state != CoreState::moving)
        refuse(a, RejectReason::wrong_state) << "no program running";
      return;
    case CommandKind::program_resume:
      if (m.program != ProgramState::paused || m.state != CoreState::moving)
        refuse(a, RejectReason::wrong_state) << "no program paused";
      return;
    case CommandKind::program_stop:
      if (m.state != CoreState::moving)
        refuse(a, RejectReason::wrong_state) << "no move or program running";
      return;
    default:
      return;
  }
}

void CommandGate::admit_home(const MachineView& m, Admission& a) const {
  if (refuse_in_fault(m, a)) return;
  if (m.homing) {
    refuse(a, RejectReason::wrong_state) << "homing already in progress";
    return;
  }
  if (m.home_wired == 0 && m.homed) {
    answer(a, "this plant needs no homing (its positions are absolute)");
    return;
  }
  if (m.state != CoreState::enabled || m.plan_pending) {
    refuse(a, RejectReason::wrong_state)
        << "cannot home while " << state_name(m.state)
        << (m.state == CoreState::disabled ? ": enable first"
                                           : ": wait until the machine is at rest");
    if (m.plan_pending) a.text << " (a plan check is pending)";
    return;
  }
  if (m.home_wired != 0xF) {
    refuse(a, RejectReason::wrong_state)
        << "drive(s) without a home switch ([hardware] inputs.home_switch):";
    for (int i = 0; i < kDrives; ++i)
      if (!(m.home_wired & (1u << i))) a.text << " " << (i + 1);
    return;
  }
  if (m.home_active != 0) {
    refuse(a, RejectReason::wrong_state) << "drive(s) already on their home switch:";
    for (int i = 0; i < kDrives; ++i)
      if (m.home_active & (1u << i)) a.text << " " << (i + 1);
    a.text << "; jog +x off the switches first";
  }
}

}  // namespace archi
