// What the commands do to the core. The gate (command_gate.hpp) has judged each one whole
// before anything changes; each is handed to the part it acts on, or acted on here where it
// takes more than one. A move, a program commit and a strategy change during a motion take
// effect when their plan check's verdict comes back (core_plans.cpp). Each is answered once.
#include "command_check.hpp"
#include "core.hpp"

namespace archi {

void Core::reply(std::uint32_t sequence, bool accepted, RejectReason reason,
                 std::string_view text) {
  replies_.reply(client_watch_.holder(), sequence, accepted, reason, text);
}

void Core::read_commands() {
  for (int i = 0; i < kCommandsPerTick; ++i) {
    const std::optional<Command> c = shared_.command.commands.pop();
    if (!c) return;
    handle(*c);
  }
}

MachineView Core::machine_view() const {
  MachineView m;
  m.state = states_.state();
  m.fault = states_.fault();
  m.shutting_down = states_.shutting_down();
  m.client_version = client_watch_.version();
  m.homed = homing_.homed();
  m.homing = homing_.active();
  m.plan_pending = plans_.pending();
  m.at_rest = supervisor_.at_rest();
  m.drives_ok = readout_.ok;
  m.drive_faults = readout_.faults;
  m.home_wired = readout_.home_wired;
  m.home_active = readout_.home_active;
  m.pose_valid = step_.pose_valid;
  m.measured = step_.measured;
  m.hold = hold_;
  m.context = context();
  m.program = program_.state();
  m.program_count = program_.count();
  m.program_checked = program_.checked();
  m.program_more = program_.more();
  m.program_motion = program_.motion();
  const bool following = source_ == Source::trajectory && trajectory_.program;
  m.program_free_slots = program_.free_slots(program_.oldest_kept(
      following ? std::optional<int>(trajectory_.index) : std::nullopt,
      plans_.pending() ? std::optional<int>(plans_.asked().first) : std::nullopt));
  m.program_start = program_.start_pose();
  m.program_context = program_.context();
  return m;
}

void Core::handle(const Command& c) {
  const Admission a = gate_.admit(c, machine_view());
  if (a.verdict == Admission::Verdict::refused || a.verdict == Admission::Verdict::answered) {
    reply(c.sequence, a.verdict == Admission::Verdict::answered, a.reason, a.text.view());
    return;
  }
  switch (c.kind) {
    case CommandKind::enable:
      on_enable(c);
      return;
    case CommandKind::disable:
      on_disable(c);
      return;
    case CommandKind::estop:
      begin_stop(StopReason::estop);
      reply(c.sequence, true, RejectReason::none, "e-stop: controlled stop, then drives off");
      return;
    case CommandKind::reset:
      on_reset(c);
      return;
    case CommandKind::jog:
      on_jog(c);
      return;
    case CommandKind::move:
      on_move(c);
      return;
    case CommandKind::program_begin:
    case CommandKind::program_segment:
    case CommandKind::program_commit:
    case CommandKind::program_start:
    case CommandKind::program_pause:
    case CommandKind::program_resume:
    case CommandKind::program_stop:
      on_program(c);
      return;
    case CommandKind::feed_override:
      on_feed(c);
      return;
    case CommandKind::single_block: {
      Text t;
      feed_.set_single_block(c.value == 1.0, t);
      publisher_.status_changed();
      reply(c.sequence, true, RejectReason::none, t.view());
      return;
    }
    case CommandKind::select_strategy:
      on_strategy(c, a);
      return;
    case CommandKind::set_gains:
      controller_.set_gains(c.kp, c.kd);
      publisher_.status_changed();
      reply(c.sequence, true, RejectReason::none, "gains set");
      return;
    case CommandKind::ping:  // answered by the gate
      return;
    case CommandKind::home:
      on_home(c);
      return;
    case CommandKind::set_work_offset:
    case CommandKind::select_work_offset:
      on_work_offset(c);
      return;
  }
}

void Core::on_enable(const Command& c) {
  controller_.reset(step_.measured);
  hold_at(step_.measured);
  supervisor_.restart_speed_window();  // drive speeds from readings with the drives on only
  drives_.set_enabled(true);
  states_.enable();
  Text t;
  t << "drives enabled, holding at ";
  pose_text(t, hold_);
  log(t.view());
  reply(c.sequence, true, RejectReason::none, t.view());
}

void Core::on_disable(const Command& c) {
  if (homing_.active())
    end_homing(homing_.homed() ? "homed; drives disabled before the safe pose"
                               : "homing stopped: drives disabled; not homed");
  states_.disable();
  drives_.set_enabled(false);
  source_ = Source::measured;
  log("drives disabled");
  reply(c.sequence, true, RejectReason::none, "drives off");
}

void Core::on_reset(const Command& c) {
  Text t;
  states_.reset(t);
  if (degraded_.active()) {  // back to four drives; enable waits for the failed one to clear
    degraded_.clear();
    controller_.use_three_drives(-1);
  }
  source_ = Source::measured;
  log(t.view());
  reply(c.sequence, true, RejectReason::none, t.view());
}

void Core::on_work_offset(const Command& c) {
  Text t;
  work_offsets_.change(c, t);
  if (program_.unload_unstarted())
    t << "; program unloaded (planned with the old offsets): load it again";
  publisher_.status_changed();
  log(t.view());
  reply(c.sequence, true, RejectReason::none, t.view());
}

void Core::on_home(const Command& c) {
  // All four drives at one speed along −x: a pure translation of the nacelle, whatever the
  // (still unknown) pose, so y and θ do not change while the references are searched.
  const double speed = config_.homing.speed;
  home_.clear();
  jog_.start(hold_);
  states_.jog_started();
  source_ = Source::jog;
  jog_.command(PoseRate(-speed, 0.0, 0.0), clock_.now() + 1.0);
  Text t;
  homing_.start(step_.measured.x(), speed, t);
  log(t.view());
  publisher_.status_changed();
  reply(c.sequence, true, RejectReason::none, t.view());
}

void Core::on_jog(const Command& c) {
  const PoseRate v = from_wire(c.velocity);
  if (states_.state() == CoreState::enabled) {
    jog_.start(hold_);
    states_.jog_started();
    source_ = Source::jog;
  }
  jog_.command(v, clock_.now() + c.lease);
  publisher_.status_changed();
  reply(c.sequence, true, RejectReason::none, v.isZero(0.0) ? "jog stopping" : "jogging");
}

void Core::on_move(const Command& c) {
  PlanRequest r;
  r.sequence = c.sequence;
  r.kind = CommandKind::move;
  r.profile = c.profile;
  r.from = to_wire(hold_);
  r.to = c.pose;
  r.duration = c.duration;
  plans_.submit(r, asked_now());
}

void Core::on_program(const Command& c) {
  switch (c.kind) {
    case CommandKind::program_begin:
      program_.begin();
      reply(c.sequence, true, RejectReason::none, "loading a program");
      return;
    case CommandKind::program_segment: {
      program_.append(from_wire(c.segment));
      publisher_.status_changed();
      Text t;
      t << "segment " << program_.count();
      reply(c.sequence, true, RejectReason::none, t.view());
      return;
    }
    case CommandKind::program_commit: {
      const PlanRequest r = program_.commit_request(c.sequence, c.value == 1.0);
      PlanExchange::Asked asked = asked_now();
      asked.first = r.first;
      plans_.submit(r, asked);
      return;
    }
    case CommandKind::program_start:
      start_trajectory(program_.window(), program_.checked(), true, program_.feed_limit());
      program_.start();
      ++motion_;
      states_.motion_started();
      source_ = Source::trajectory;
      log("program started");
      reply(c.sequence, true, RejectReason::none, "program started");
      return;
    case CommandKind::program_pause:
      trajectory_.pause();
      program_.pause();
      reply(c.sequence, true, RejectReason::none, "pausing: decelerating along the path");
      return;
    case CommandKind::program_resume:
      trajectory_.resume(granted_feed());
      program_.resume();
      reply(c.sequence, true, RejectReason::none, "resuming");
      return;
    case CommandKind::program_stop:
      begin_stop(StopReason::program_stop);
      reply(c.sequence, true, RejectReason::none, "stopping along the path, then holding");
      return;
    default:
      return;
  }
}

void Core::on_feed(const Command& c) {
  const bool following =
      states_.state() == CoreState::moving && program_.state() != ProgramState::paused;
  Text t;
  feed_.set_override(c.value, following, trajectory_.feed_limit, t);
  if (following) trajectory_.feed_target = granted_feed();
  publisher_.status_changed();
  reply(c.sequence, true, RejectReason::none, t.view());
}

void Core::on_strategy(const Command& c, const Admission& a) {
  if (a.verdict == Admission::Verdict::proceed) {
    reply(c.sequence, true, RejectReason::none,
          change_strategy(c.strategy, c.value, a.text.view()).view());
    return;
  }
  // During a move or a program: the rest of the motion, from the current segment and time,
  // under the new strategy and preload; the verdict is taken in finish_strategy_change.
  const PlanRequest r = trajectory_.rest_request(c.sequence);
  PlanExchange::Asked asked = asked_now();
  asked.strategy = c.strategy;
  asked.preload = c.value;
  asked.first = r.first;
  asked.motion = motion_;
  plans_.submit(r, asked);
}

}  // namespace archi
