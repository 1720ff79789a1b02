// What the commands do to the core. The gate (command_gate.hpp) has judged each one whole
// before anything changes; a move, a program commit and a strategy change during a motion take
// effect when their plan check's verdict comes back (plan_exchange.hpp). Each is answered once.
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

MotionContext Core::context() const {
  MotionContext m;
  m.strategy = controller_.strategy();
  m.preload = controller_.preload();
  m.kp = controller_.settings().kp;
  m.kd = controller_.settings().kd;
  m.holder = client_watch_.holder();
  return m;
}

PlanExchange::Asked Core::asked_now() const {
  PlanExchange::Asked a;
  a.context = context();
  a.strategy = a.context.strategy;
  a.preload = a.context.preload;
  a.from = hold_;
  return a;
}

void Core::cancel_plan(std::string_view why) {
  if (plans_.cancel(why) && plans_.kind() == CommandKind::program_commit) program_.drop_batch();
}

void Core::take_plan_results() {
  const std::optional<PlanResult> r = plans_.take();
  if (!r) return;
  if (r->kind == CommandKind::select_strategy) {
    finish_strategy_change(*r);
    return;
  }
  const PlanExchange::Asked& asked = plans_.asked();
  Text t;
  const bool same_context = context() == asked.context;
  if (r->kind == CommandKind::program_commit) {
    const bool batch = !program_.loading();
    if (r->ok && same_context) {
      program_.check_passed(r->feed_limit, r->open_end, asked.context);
      if (batch) extend_program(r->feed_limit, r->open_end);
      publisher_.status_changed();
      plans_.answer(true, RejectReason::none, text_of(r->text));
      return;
    }
    if (r->ok) {
      describe_change(asked.context, context(), t);
      t << " while the program was being checked: load it again";
    }
    // The batch is dropped: a first part leaves no program, a later batch what was checked
    // before it, which runs on and holds at its end.
    program_.drop_batch();
    if (batch) {
      if (!r->ok) t << text_of(r->text);
      plans_.answer(false, r->ok ? RejectReason::wrong_state : r->reason, t.view());
      return;
    }
    plans_.answer(false, r->ok ? RejectReason::wrong_state : r->reason,
                  r->ok ? t.view() : text_of(r->text));
    return;
  }
  if (!r->ok) {
    if (homing_.step() == Homing::to_safe_pose) {
      Text h;
      h << "homed; the move to the safe pose was refused: " << text_of(r->text);
      end_homing(h.view());
    }
    plans_.answer(false, r->reason, text_of(r->text));
    return;
  }
  if (!same_context) {
    if (homing_.step() == Homing::to_safe_pose)
      end_homing("homed; the context changed before the move to the safe pose");
    describe_change(asked.context, context(), t);
    t << " while the move was being checked: send it again";
    plans_.answer(false, RejectReason::wrong_state, t.view());
    return;
  }
  if (states_.fault() != FaultCode::none || states_.state() != CoreState::enabled ||
      hold_ != asked.from) {
    if (homing_.step() == Homing::to_safe_pose)
      end_homing("homed; the machine changed state before the move to the safe pose");
    plans_.answer(false, RejectReason::wrong_state,
                  "the machine changed state while the move was being checked; send it again");
    return;
  }
  move_segment_ = from_wire(r->segment);
  start_trajectory(SegmentWindow{&move_segment_, 1}, 1, false, r->feed_limit);
  ++motion_;
  states_.motion_started();
  source_ = Source::trajectory;
  log(text_of(r->text));
  plans_.answer(true, RejectReason::none, text_of(r->text));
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
      PlanRequest r;
      r.sequence = c.sequence;
      r.kind = CommandKind::program_commit;
      r.segments = program_.window();
      r.open_end = c.value == 1.0;
      if (program_.loading()) {
        r.first = 0;
        r.count = program_.count();
        r.feed_limit = kMaxFeedOverride;
      } else {
        // The batch with the checked segment it joins, whose end alone is sampled again, at
        // most at the feed the program already runs at (a lower one lowers it).
        r.first = program_.checked() - 1;
        r.count = program_.count() - r.first;
        r.start_time = r.segments[r.first].duration;
        r.feed_limit = program_.feed_limit();
      }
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
      trajectory_.feed_target = 0.0;
      program_.pause();
      reply(c.sequence, true, RejectReason::none, "pausing: decelerating along the path");
      return;
    case CommandKind::program_resume:
      trajectory_.feed_target = granted_feed();
      program_.resume();
      if (trajectory_.block_stop) {  // single block: run the next block
        trajectory_.block_stop = false;
        trajectory_.released_block_end = trajectory_.stop_at;
      }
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
  PlanRequest r;
  r.sequence = c.sequence;
  r.kind = CommandKind::select_strategy;
  r.segments = trajectory_.segments;
  r.first = trajectory_.index;
  r.count = trajectory_.count - trajectory_.index;
  r.start_time = trajectory_.t;
  r.open_end = trajectory_.streaming;
  r.feed_limit = trajectory_.feed_limit;
  PlanExchange::Asked asked = asked_now();
  asked.strategy = c.strategy;
  asked.preload = c.value;
  asked.first = r.first;
  asked.motion = motion_;
  plans_.submit(r, asked);
}

void Core::finish_strategy_change(const PlanResult& r) {
  const PlanExchange::Asked& asked = plans_.asked();
  Text t;
  if (context() != asked.context) {
    describe_change(asked.context, context(), t);
    t << " while the rest of the motion was being checked: strategy unchanged, send it again";
    plans_.answer(false, RejectReason::wrong_state, t.view());
    return;
  }
  const bool same_motion = states_.state() == CoreState::moving && motion_ == asked.motion;
  if (same_motion) {
    if (!r.ok) {
      plans_.answer(false, r.reason, text_of(r.text));
      return;
    }
    t << "during the " << (trajectory_.program ? "program" : "move")
      << ", blended; its rest checked: peak ";
    t.fixed(r.peak_drive_force, 0) << " N";
    plans_.answer(true, RejectReason::none,
                  change_strategy(asked.strategy, asked.preload, t.view()).view());
    return;
  }
  const CoreState state = states_.state();
  if (states_.fault() == FaultCode::none &&
      (state == CoreState::enabled || state == CoreState::jogging)) {
    // The motion ended before its rest was checked: what remains is what a change at rest
    // meets, so the change is made as at rest, whatever the verdict on the motion that ended.
    plans_.answer(true, RejectReason::none,
                  change_strategy(asked.strategy, asked.preload,
                                  "at rest: the motion ended before its rest was checked")
                      .view());
    return;
  }
  // A stop or a fault cancels the check (cancel_plan): not reached, kept as a refusal.
  t << "the machine is " << state_name(state) << ": strategy unchanged";
  plans_.answer(false, RejectReason::wrong_state, t.view());
}

Core::Text Core::change_strategy(Strategy strategy, double preload, std::string_view how) {
  controller_.select_strategy(strategy, preload);
  publisher_.status_changed();
  Text t;
  t << "strategy " << strategy_name(strategy) << ", preload ";
  t.fixed(preload, 1) << " N";
  if (!how.empty()) t << " " << how;
  log(t.view());
  return t;
}

}  // namespace archi
