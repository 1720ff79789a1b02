// The commands' side of the core: each command is validated fully (fields, then state, then
// for moves and programs the plan check) before anything changes, and answered once.
#include <cmath>

#include "archi/model/workspace.hpp"
#include "command_check.hpp"
#include "core.hpp"

namespace archi {

namespace {

constexpr double kStartTolerance = 1.0e-4;  ///< m: a program must start where the machine holds
constexpr double kStartToleranceTheta = 1.0e-3;  ///< rad

template <std::size_t N>
void pose_text(FixedText<N>& t, const Pose& x) {
  t << "(";
  t.fixed(x.x() * 1000.0, 1) << " mm, ";
  t.fixed(x.y() * 1000.0, 1) << " mm, ";
  t.fixed(degrees(x.z()), 2) << " deg)";
}

/// "G54".."G59", "G92" (work_system_name without allocating).
template <std::size_t N>
void work_system_text(FixedText<N>& t, int system) {
  if (system == kG92Shift)
    t << "G92";
  else
    t << "G5" << (3 + system);
}

}  // namespace

void Core::reply(std::uint32_t sequence, bool accepted, RejectReason reason,
                 std::string_view text) {
  reply_to(client_watch_.holder(), sequence, accepted, reason, text);
}

void Core::reply_to(std::uint64_t token, std::uint32_t sequence, bool accepted, RejectReason reason,
                    std::string_view text) {
  CommandReply r;
  r.sequence = sequence;
  r.accepted = accepted;
  r.reason = accepted ? RejectReason::none : reason;
  copy_text(r.text, text);
  if (accepted)
    ++accepted_;
  else
    ++rejected_;
  publisher_.status_changed();
  // Tagged with the token of the holder that sent the command: every client sees every reply,
  // only that holder takes it. A plan check's answer goes to the holder that asked for it,
  // even if another holder has taken the channel meanwhile (answer_plan).
  ReplyRecord record;
  record.token = token;
  record.reply = r;
  shared_.core.replies.publish(record);
}

void Core::read_commands() {
  for (int i = 0; i < kCommandsPerTick; ++i) {
    const std::optional<Command> c = shared_.command.commands.pop();
    if (!c) return;
    handle(*c);
  }
}

void Core::handle(const Command& c) {
  Text why;
  if (command_checksum(c) != c.checksum) {
    reply(c.sequence, false, RejectReason::corrupt_record,
          "checksum mismatch: the record was damaged or written by another build; send it again");
    return;
  }
  if (client_watch_.version() != kProtocolVersion) {
    why << "this core speaks protocol version " << kProtocolVersion << ", the client announced "
        << client_watch_.version() << ": use a client from the same build";
    reply(c.sequence, false, RejectReason::version_mismatch, why.view());
    return;
  }
  if (const RejectReason r = check_fields(c, config_.machine, settings_, why);
      r != RejectReason::none) {
    reply(c.sequence, false, r, why.view());
    return;
  }
  if (shutting_down_ && c.kind != CommandKind::estop && c.kind != CommandKind::disable &&
      c.kind != CommandKind::ping) {
    reply(c.sequence, false, RejectReason::shutting_down,
          "the core is stopping the machine to exit (stop signal or end of --duration); start it "
          "again");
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
    case CommandKind::single_block:
      single_block_ = c.value == 1.0;
      publisher_.status_changed();
      reply(c.sequence, true, RejectReason::none,
            single_block_ ? "single block: a program pauses at the end of each block (Resume runs "
                            "the next)"
                          : "single block off");
      return;
    case CommandKind::select_strategy:
      on_strategy(c);
      return;
    case CommandKind::set_gains:
      on_gains(c);
      return;
    case CommandKind::ping:
      reply(c.sequence, true, RejectReason::none, "pong");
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

bool Core::reject_in_fault(const Command& c) {
  if (fault_ == FaultCode::none) return false;
  Text t;
  t << "fault latched (" << fault_name(fault_) << "): reset it first, at rest";
  reply(c.sequence, false, RejectReason::fault_latched, t.view());
  return true;
}

void Core::on_enable(const Command& c) {
  if (reject_in_fault(c)) return;
  if (state_ != CoreState::disabled) {
    if (state_ == CoreState::stopping) {
      reply(c.sequence, false, RejectReason::wrong_state, "a controlled stop is in progress");
    } else {
      reply(c.sequence, true, RejectReason::none, "drives already enabled");
    }
    return;
  }
  Text t;
  if (!readout_.ok) {
    t << "the drives report a fault (bits " << readout_.faults
      << "): clear it at the drives before enabling";
    reply(c.sequence, false, RejectReason::wrong_state, t.view());
    return;
  }
  if (!step_.pose_valid) {
    reply(c.sequence, false, RejectReason::workspace,
          "no pose from the encoders: check the drives before enabling");
    return;
  }
  const WorkspaceCheck here = check_workspace(config_.machine, step_.measured);
  if (!here.ok()) {
    t << "the machine is outside its workspace (";
    describe_violation(here, t);
    t << "): move it by hand before enabling";
    reply(c.sequence, false, RejectReason::workspace, t.view());
    return;
  }
  controller_.reset(step_.measured);
  hold_at(step_.measured);
  supervisor_.restart_speed_window();  // drive speeds from readings with the drives on only
  drives_.set_enabled(true);
  drives_enabled_ = true;
  state_ = CoreState::enabled;
  t << "drives enabled, holding at ";
  pose_text(t, hold_);
  log(t.view());
  reply(c.sequence, true, RejectReason::none, t.view());
}

void Core::on_disable(const Command& c) {
  switch (state_) {
    case CoreState::disabled:
    case CoreState::fault:
      reply(c.sequence, true, RejectReason::none, "drives already off");
      return;
    case CoreState::enabled:
      if (homing_ != Homing::idle)
        end_homing(homed_ ? "homed; drives disabled before the safe pose"
                          : "homing stopped: drives disabled; not homed");
      drives_enabled_ = false;
      drives_.set_enabled(false);
      state_ = CoreState::disabled;
      source_ = Source::measured;
      log("drives disabled");
      reply(c.sequence, true, RejectReason::none, "drives off");
      return;
    default: {
      Text t;
      t << "the machine is " << state_name(state_) << ": stop it first (or e-stop)";
      reply(c.sequence, false, RejectReason::not_at_rest, t.view());
    }
  }
}

void Core::on_reset(const Command& c) {
  if (fault_ == FaultCode::none) {
    reply(c.sequence, true, RejectReason::none, "no fault latched");
    return;
  }
  if (state_ == CoreState::stopping || !supervisor_.at_rest()) {
    reply(c.sequence, false, RejectReason::not_at_rest,
          "the machine is still moving: reset once it is at rest");
    return;
  }
  Text t;
  t << "fault cleared (" << fault_name(fault_) << "); drives off: enable to continue";
  fault_ = FaultCode::none;
  fault_text_[0] = '\0';
  if (degraded_drive_ >= 0) {  // back to four drives; enable waits for the failed one to clear
    degraded_drive_ = -1;
    controller_.use_three_drives(-1);
  }
  state_ = CoreState::disabled;
  source_ = Source::measured;
  log(t.view());
  reply(c.sequence, true, RejectReason::none, t.view());
}

bool Core::reject_not_homed(const Command& c) {
  if (homed_ && homing_ == Homing::idle) return false;
  if (homing_ != Homing::idle) {
    reply(c.sequence, false, RejectReason::wrong_state,
          "homing in progress: wait for it to end (or stop it)");
    return true;
  }
  reply(c.sequence, false, RejectReason::not_homed,
        "not homed: only drive-space jogs (all drives together along x) and home are allowed; run "
        "home");
  return true;
}

void Core::on_work_offset(const Command& c) {
  Text t;
  const bool program_running =
      program_state_ == ProgramState::running || program_state_ == ProgramState::paused;
  if (state_ == CoreState::moving || state_ == CoreState::stopping ||
      state_ == CoreState::jogging || program_running || homing_ != Homing::idle) {
    t << "the machine is " << state_name(state_) << (program_running ? " (a program runs)" : "")
      << ": change work offsets at rest";
    reply(c.sequence, false, RejectReason::wrong_state, t.view());
    return;
  }
  if (plan_pending_) {
    reply(c.sequence, false, RejectReason::wrong_state,
          "a plan check is in progress: change work offsets once it is answered");
    return;
  }
  work_system_text(t, c.work_system);
  if (c.kind == CommandKind::set_work_offset) {
    if (c.work_system == kG92Shift)
      work_offsets_.g92 = c.work_offset;
    else
      work_offsets_.system[static_cast<std::size_t>(c.work_system - 1)] = c.work_offset;
    t << " set to ";
    pose_text(t, from_wire(c.work_offset));
  } else {
    work_offsets_.active = c.work_system;
    t << " active";
  }
  if (program_state_ == ProgramState::loading || program_state_ == ProgramState::ready) {
    program_state_ = ProgramState::empty;
    program_count_ = program_checked_ = 0;
    program_more_ = false;
    program_motion_ = 0.0;
    t << "; program unloaded (planned with the old offsets): load it again";
  }
  if (offset_store_) offset_store_->publish(work_offsets_);
  publisher_.status_changed();
  log(t.view());
  reply(c.sequence, true, RejectReason::none, t.view());
}

void Core::on_home(const Command& c) {
  if (reject_in_fault(c)) return;
  if (homing_ != Homing::idle) {
    reply(c.sequence, false, RejectReason::wrong_state, "homing already in progress");
    return;
  }
  if (readout_.home_wired == 0 && homed_) {
    reply(c.sequence, true, RejectReason::none,
          "this plant needs no homing (its positions are absolute)");
    return;
  }
  if (state_ != CoreState::enabled || plan_pending_) {
    Text t;
    t << "cannot home while " << state_name(state_)
      << (state_ == CoreState::disabled ? ": enable first" : ": wait until the machine is at rest");
    if (plan_pending_) t << " (a plan check is pending)";
    reply(c.sequence, false, RejectReason::wrong_state, t.view());
    return;
  }
  Text t;
  if (readout_.home_wired != 0xF) {
    t << "drive(s) without a home switch ([hardware] inputs.home_switch):";
    for (int i = 0; i < kDrives; ++i)
      if (!(readout_.home_wired & (1u << i))) t << " " << (i + 1);
    reply(c.sequence, false, RejectReason::wrong_state, t.view());
    return;
  }
  if (readout_.home_active != 0) {
    t << "drive(s) already on their home switch:";
    for (int i = 0; i < kDrives; ++i)
      if (readout_.home_active & (1u << i)) t << " " << (i + 1);
    t << "; jog +x off the switches first";
    reply(c.sequence, false, RejectReason::wrong_state, t.view());
    return;
  }
  // All four drives at one speed along −x: a pure translation of the nacelle, whatever the
  // (still unknown) pose, so y and θ do not change while the references are searched.
  const double speed = config_.homing.speed;
  homed_ = false;
  home_seen_ = 0;
  home_switch_seen_ = 0;
  homing_start_x_ = step_.measured.x();
  jog_.reset(hold_);
  state_ = CoreState::jogging;
  source_ = Source::jog;
  jog_at_boundary_ = false;
  jog_.command(PoseRate(-speed, 0.0, 0.0));
  jog_lease_end_ = now_ + 1.0;
  homing_ = Homing::seeking;
  t << "homing: all drives toward -x at ";
  t.fixed(speed * 1000.0, 1) << " mm/s until the home references";
  copy_text(homing_text_, t.view());
  log(t.view());
  publisher_.status_changed();
  reply(c.sequence, true, RejectReason::none, t.view());
}

void Core::on_jog(const Command& c) {
  if (reject_in_fault(c)) return;
  const PoseRate v = from_wire(c.velocity);
  if (homing_ != Homing::idle) {
    reply(c.sequence, false, RejectReason::wrong_state,
          "homing in progress: wait for it to end (or stop it)");
    return;
  }
  if (!homed_ && (v.y() != 0.0 || v.z() != 0.0 || std::abs(v.x()) > config_.homing.jog_speed)) {
    // Before homing the pose is an assumption: only the motion every drive shares (the same
    // speed on all four, a translation along x that no pose error changes) and slowly.
    Text t;
    t << "not homed: only drive-space jogs (x only, all drives together, at most ";
    t.fixed(config_.homing.jog_speed * 1000.0, 0) << " mm/s) and home are allowed";
    reply(c.sequence, false, RejectReason::not_homed, t.view());
    return;
  }
  if (state_ == CoreState::enabled) {
    jog_.reset(hold_);
    state_ = CoreState::jogging;
    source_ = Source::jog;
    jog_at_boundary_ = false;
  } else if (state_ != CoreState::jogging) {
    Text t;
    t << "cannot jog while " << state_name(state_)
      << (state_ == CoreState::disabled ? ": enable first" : ": wait until the machine is at rest");
    reply(c.sequence, false, RejectReason::wrong_state, t.view());
    return;
  }
  if (v.isZero(0.0)) {
    jog_.stop();
  } else {
    if (jog_.commanded() != v) jog_at_boundary_ = false;
    jog_.command(v);
  }
  jog_lease_end_ = now_ + c.lease;
  publisher_.status_changed();
  reply(c.sequence, true, RejectReason::none, v.isZero(0.0) ? "jog stopping" : "jogging");
}

void Core::on_move(const Command& c) {
  if (reject_in_fault(c)) return;
  if (reject_not_homed(c)) return;
  if (state_ != CoreState::enabled) {
    Text t;
    t << "cannot move while " << state_name(state_)
      << (state_ == CoreState::disabled ? ": enable first" : ": wait until the machine is at rest");
    reply(c.sequence, false, RejectReason::wrong_state, t.view());
    return;
  }
  if (plan_pending_) {
    reply(c.sequence, false, RejectReason::wrong_state, "another plan check is in progress");
    return;
  }
  PlanRequest r;
  r.sequence = c.sequence;
  r.kind = CommandKind::move;
  r.profile = c.profile;
  r.from = to_wire(hold_);
  r.to = c.pose;
  r.duration = c.duration;
  if (submit_plan(r, controller_.strategy(), controller_.preload())) plan_from_ = hold_;
}

Core::MotionContext Core::context() const {
  MotionContext m;
  m.strategy = controller_.strategy();
  m.preload = controller_.preload();
  m.kp = controller_.settings().kp;
  m.kd = controller_.settings().kd;
  m.holder = client_watch_.holder();
  return m;
}

void Core::describe_change(const MotionContext& then, Text& t) const {
  const MotionContext now = context();
  if (now.holder != then.holder)
    t << "another client took the command channel";
  else if (now.strategy != then.strategy || now.preload != then.preload)
    t << "the strategy or preload changed";
  else if (now.kp != then.kp || now.kd != then.kd)
    t << "the gains changed";
  else
    t << "nothing";
}

bool Core::submit_plan(PlanRequest request, Strategy strategy, double preload) {
  // Checked under the strategy the machine will run it with.
  request.control = config_.control;
  request.control.strategy = strategy;
  request.control.preload = preload;
  const std::uint64_t ticket = planner_.request(request);
  if (ticket == 0) {
    reply(request.sequence, false, RejectReason::wrong_state, "the planner is busy; send it again");
    return false;
  }
  plan_pending_ = true;
  plan_answered_ = false;
  plan_ticket_ = ticket;
  plan_sequence_ = request.sequence;
  plan_kind_ = request.kind;
  plan_context_ = context();
  return true;
}

void Core::cancel_plan(std::string_view why) {
  if (!plan_pending_ || plan_answered_) return;
  planner_.cancel(plan_ticket_);
  plan_answered_ = true;
  if (plan_kind_ == CommandKind::program_commit) {
    program_motion_ = 0.0;
    if (program_state_ == ProgramState::loading) {
      program_state_ = ProgramState::empty;
      program_count_ = 0;
      program_checked_ = 0;
    } else {
      program_count_ = program_checked_;  // a streamed batch: dropped
    }
  }
  if (plan_kind_ == CommandKind::select_strategy) {
    answer_plan(
        false, RejectReason::plan_cancelled,
        "strategy change cancelled: a stop or a fault came before the rest of the motion was "
        "checked; strategy unchanged");
    return;
  }
  answer_plan(false, RejectReason::plan_cancelled, why);
}

void Core::take_plan_results() {
  const std::optional<PlanResult> r = planner_.result();
  if (!r || r->ticket != plan_ticket_) return;
  plan_pending_ = false;
  if (plan_answered_) return;  // cancelled: answered when the stop came
  if (r->kind == CommandKind::select_strategy) {
    finish_strategy_change(*r);
    return;
  }
  Text t;
  const bool same_context = context() == plan_context_;
  if (r->kind == CommandKind::program_commit) {
    program_motion_ = 0.0;
    const bool batch = program_state_ != ProgramState::loading;
    if (r->ok && same_context) {
      if (batch) {
        extend_program(program_count_, r->feed_limit, r->open_end);
      } else {
        program_state_ = ProgramState::ready;
        program_context_ = plan_context_;
        program_feed_limit_ = r->feed_limit;
        program_checked_ = program_count_;
        program_more_ = r->open_end;
      }
      publisher_.status_changed();
      answer_plan(true, RejectReason::none, text_of(r->text));
      return;
    }
    if (r->ok) {
      describe_change(plan_context_, t);
      t << " while the program was being checked: load it again";
    }
    if (batch) {
      // The batch is dropped; what was checked runs on and holds at its end.
      program_count_ = program_checked_;
      if (!r->ok) t << text_of(r->text);
      answer_plan(false, r->ok ? RejectReason::wrong_state : r->reason, t.view());
      return;
    }
    program_state_ = ProgramState::empty;
    program_count_ = 0;
    program_checked_ = 0;
    answer_plan(false, r->ok ? RejectReason::wrong_state : r->reason,
                r->ok ? t.view() : text_of(r->text));
    return;
  }
  if (!r->ok) {
    if (homing_ == Homing::to_safe_pose) {
      Text h;
      h << "homed; the move to the safe pose was refused: " << text_of(r->text);
      end_homing(h.view());
    }
    answer_plan(false, r->reason, text_of(r->text));
    return;
  }
  if (!same_context) {
    if (homing_ == Homing::to_safe_pose)
      end_homing("homed; the context changed before the move to the safe pose");
    describe_change(plan_context_, t);
    t << " while the move was being checked: send it again";
    answer_plan(false, RejectReason::wrong_state, t.view());
    return;
  }
  if (fault_ != FaultCode::none || state_ != CoreState::enabled || hold_ != plan_from_) {
    if (homing_ == Homing::to_safe_pose)
      end_homing("homed; the machine changed state before the move to the safe pose");
    answer_plan(false, RejectReason::wrong_state,
                "the machine changed state while the move was being checked; send it again");
    return;
  }
  move_segment_ = from_wire(r->segment);
  start_trajectory(SegmentWindow{&move_segment_, 1}, 1, false, r->feed_limit);
  ++motion_;
  state_ = CoreState::moving;
  source_ = Source::trajectory;
  log(text_of(r->text));
  answer_plan(true, RejectReason::none, text_of(r->text));
}

void Core::on_program(const Command& c) {
  Text t;
  const bool running =
      program_state_ == ProgramState::running || program_state_ == ProgramState::paused;
  switch (c.kind) {
    case CommandKind::program_begin:
      if (running || plan_pending_) {
        reply(c.sequence, false, RejectReason::wrong_state,
              "a program is running or being checked");
        return;
      }
      program_count_ = 0;
      program_checked_ = 0;
      program_more_ = false;
      program_motion_ = 0.0;
      program_state_ = ProgramState::loading;
      reply(c.sequence, true, RejectReason::none, "loading a program");
      return;
    case CommandKind::program_segment: {
      const bool first_part = program_state_ == ProgramState::loading && !plan_pending_;
      const bool streaming = program_more_ && (program_state_ == ProgramState::ready || running);
      if (!first_part && !streaming) {
        reply(c.sequence, false, RejectReason::program_invalid,
              program_state_ == ProgramState::loading
                  ? "the program is being checked: wait for program_commit's answer"
                  : "no program being loaded or streaming: send program_begin first");
        return;
      }
      if (program_count_ - oldest_kept_segment() >= static_cast<int>(kProgramCapacity)) {
        t << "the core's program queue is full (" << static_cast<int>(kProgramCapacity)
          << " segments): send more as the running segment frees slots";
        reply(c.sequence, false, RejectReason::program_invalid, t.view());
        return;
      }
      if (program_motion_ + c.segment.duration > settings_.max_program_motion) {
        t << "a program commit holds at most ";
        t.fixed(settings_.max_program_motion, 0)
            << " s of motion (so that its check stays bounded): commit it in parts";
        reply(c.sequence, false, RejectReason::program_invalid, t.view());
        return;
      }
      program_motion_ += c.segment.duration;
      program_[static_cast<std::size_t>(program_count_) % kProgramCapacity] = from_wire(c.segment);
      ++program_count_;
      publisher_.status_changed();
      t << "segment " << program_count_;
      reply(c.sequence, true, RejectReason::none, t.view());
      return;
    }
    case CommandKind::program_commit: {
      const bool first_part = program_state_ == ProgramState::loading;
      const bool batch = program_more_ && (program_state_ == ProgramState::ready || running);
      if ((!first_part && !batch) || plan_pending_) {
        reply(c.sequence, false,
              plan_pending_ ? RejectReason::wrong_state : RejectReason::program_invalid,
              plan_pending_ ? "a plan check is in progress: commit once it is answered"
                            : "no program being loaded: send program_begin first");
        return;
      }
      PlanRequest r;
      r.sequence = c.sequence;
      r.kind = CommandKind::program_commit;
      r.segments = SegmentWindow{program_.data(), static_cast<std::int32_t>(kProgramCapacity)};
      r.open_end = c.value == 1.0;
      if (first_part) {
        r.first = 0;
        r.count = program_count_;
        r.feed_limit = kMaxFeedOverride;
      } else {
        if (program_count_ == program_checked_) {
          reply(c.sequence, false, RejectReason::program_invalid,
                "no segments since the last commit: send the next batch first");
          return;
        }
        // The batch with the checked segment it joins, whose end alone is sampled again, at
        // most at the feed the program already runs at (a lower one lowers it).
        r.first = program_checked_ - 1;
        r.count = program_count_ - r.first;
        r.start_time = r.segments[r.first].duration;
        r.feed_limit = program_feed_limit_;
      }
      if (submit_plan(r, controller_.strategy(), controller_.preload()))
        plan_window_first_ = r.first;
      return;
    }
    case CommandKind::program_start: {
      if (reject_not_homed(c)) return;
      if (reject_in_fault(c)) return;
      if (program_state_ != ProgramState::ready) {
        reply(c.sequence, false, RejectReason::program_invalid,
              "no checked program: load and commit one first");
        return;
      }
      if (plan_pending_) {
        reply(
            c.sequence, false, RejectReason::wrong_state,
            "a plan check (a move or a strategy change) is in progress: start once it is answered");
        return;
      }
      if (state_ != CoreState::enabled) {
        t << "cannot start a program while " << state_name(state_);
        reply(c.sequence, false, RejectReason::wrong_state, t.view());
        return;
      }
      if (context() != program_context_) {
        describe_change(program_context_, t);
        t << " since the program was checked: load it again";
        reply(c.sequence, false, RejectReason::program_invalid, t.view());
        return;
      }
      const Pose start = program_[0].start;
      if ((start.head<2>() - hold_.head<2>()).norm() > kStartTolerance ||
          std::abs(start.z() - hold_.z()) > kStartToleranceTheta) {
        t << "the program starts at ";
        pose_text(t, start);
        t << ", not where the machine holds: move there first";
        reply(c.sequence, false, RejectReason::wrong_state, t.view());
        return;
      }
      start_trajectory(SegmentWindow{program_.data(), static_cast<std::int32_t>(kProgramCapacity)},
                       program_checked_, true, program_feed_limit_);
      starved_ = 0;
      ++motion_;
      state_ = CoreState::moving;
      source_ = Source::trajectory;
      program_state_ = ProgramState::running;
      log("program started");
      reply(c.sequence, true, RejectReason::none, "program started");
      return;
    }
    case CommandKind::program_pause:
      if (program_state_ != ProgramState::running || state_ != CoreState::moving) {
        reply(c.sequence, false, RejectReason::wrong_state, "no program running");
        return;
      }
      trajectory_.feed_target = 0.0;
      program_state_ = ProgramState::paused;
      reply(c.sequence, true, RejectReason::none, "pausing: decelerating along the path");
      return;
    case CommandKind::program_resume:
      if (program_state_ != ProgramState::paused || state_ != CoreState::moving) {
        reply(c.sequence, false, RejectReason::wrong_state, "no program paused");
        return;
      }
      trajectory_.feed_target = granted_feed();
      program_state_ = ProgramState::running;
      if (trajectory_.block_stop) {  // single block: run the next block
        trajectory_.block_stop = false;
        trajectory_.released_block_end = trajectory_.stop_at;
      }
      reply(c.sequence, true, RejectReason::none, "resuming");
      return;
    case CommandKind::program_stop:
      if (state_ != CoreState::moving) {
        reply(c.sequence, false, RejectReason::wrong_state, "no move or program running");
        return;
      }
      begin_stop(StopReason::program_stop);
      reply(c.sequence, true, RejectReason::none, "stopping along the path, then holding");
      return;
    default:
      return;
  }
}

void Core::on_feed(const Command& c) {
  feed_override_ = c.value;
  const bool following = state_ == CoreState::moving && program_state_ != ProgramState::paused;
  if (following) trajectory_.feed_target = granted_feed();
  publisher_.status_changed();
  Text t;
  t << "feed override ";
  t.fixed(c.value * 100.0, 0) << " %";
  if (following && granted_feed() < feed_override_) {
    t << ", this motion runs at most ";
    t.fixed(trajectory_.feed_limit * 100.0, 0) << " % (its plan check: drive limits)";
  }
  reply(c.sequence, true, RejectReason::none, t.view());
}

void Core::on_strategy(const Command& c) {
  if (state_ == CoreState::stopping) {
    reply(c.sequence, false, RejectReason::wrong_state,
          "a controlled stop is in progress: change the strategy once the machine holds or is off");
    return;
  }
  if (plan_pending_) {
    reply(
        c.sequence, false, RejectReason::wrong_state,
        "a plan check is in progress (a move, a program or a strategy change): change the strategy "
        "once that command is answered");
    return;
  }
  // The preload only means something to the two-arm strategy.
  const bool same = c.strategy == controller_.strategy() &&
                    (c.strategy != Strategy::two_arm || c.value == controller_.preload());
  if (state_ != CoreState::moving || same) {
    // At rest, holding or jogging: the motion to come is checked under the new strategy when
    // it is asked for; a jog's forces are limited by the controller.
    change_strategy(client_watch_.holder(), c.sequence, c.strategy, c.value,
                    same ? "(unchanged)" : "");
    return;
  }
  // During a move or a program: a new context, checked before it is taken. The rest of the
  // motion, from the current segment and time, under the new strategy and preload; the result
  // is taken in finish_strategy_change.
  PlanRequest r;
  r.sequence = c.sequence;
  r.kind = CommandKind::select_strategy;
  r.segments = trajectory_.segments;
  r.first = trajectory_.index;
  r.count = trajectory_.count - trajectory_.index;
  r.start_time = trajectory_.t;
  r.open_end = trajectory_.streaming;
  r.feed_limit = trajectory_.feed_limit;
  if (!submit_plan(r, c.strategy, c.value)) return;
  plan_window_first_ = r.first;
  plan_motion_ = motion_;
  plan_strategy_ = c.strategy;
  plan_preload_ = c.value;
}

void Core::finish_strategy_change(const PlanResult& r) {
  Text t;
  if (context() != plan_context_) {
    describe_change(plan_context_, t);
    t << " while the rest of the motion was being checked: strategy unchanged, send it again";
    answer_plan(false, RejectReason::wrong_state, t.view());
    return;
  }
  const bool same_motion = state_ == CoreState::moving && motion_ == plan_motion_;
  if (same_motion) {
    if (!r.ok) {
      answer_plan(false, r.reason, text_of(r.text));
      return;
    }
    t << "during the " << (trajectory_.program ? "program" : "move")
      << ", blended; its rest checked: peak ";
    t.fixed(r.peak_drive_force, 0) << " N";
    change_strategy(plan_context_.holder, plan_sequence_, plan_strategy_, plan_preload_, t.view());
    return;
  }
  if (fault_ == FaultCode::none && (state_ == CoreState::enabled || state_ == CoreState::jogging)) {
    // The motion ended before its rest was checked: what remains is what a change at rest
    // meets, so the change is made as at rest, whatever the verdict on the motion that ended.
    change_strategy(plan_context_.holder, plan_sequence_, plan_strategy_, plan_preload_,
                    "at rest: the motion ended before its rest was checked");
    return;
  }
  // A stop or a fault cancels the check (cancel_plan): not reached, kept as a refusal.
  t << "the machine is " << state_name(state_) << ": strategy unchanged";
  answer_plan(false, RejectReason::wrong_state, t.view());
}

void Core::change_strategy(std::uint64_t holder, std::uint32_t sequence, Strategy strategy,
                           double preload, std::string_view how) {
  controller_.select_strategy(strategy, preload);
  publisher_.status_changed();
  Text t;
  t << "strategy " << strategy_name(strategy) << ", preload ";
  t.fixed(preload, 1) << " N";
  if (!how.empty()) t << " " << how;
  log(t.view());
  reply_to(holder, sequence, true, RejectReason::none, t.view());
}

void Core::on_gains(const Command& c) {
  if (state_ != CoreState::disabled && state_ != CoreState::enabled) {
    reply(c.sequence, false, RejectReason::wrong_state,
          "change gains at rest (disabled or holding)");
    return;
  }
  if (plan_pending_) {
    reply(c.sequence, false, RejectReason::wrong_state,
          "a plan check is in progress: change the gains once that command is answered");
    return;
  }
  controller_.set_gains(c.kp, c.kd);
  publisher_.status_changed();
  reply(c.sequence, true, RejectReason::none, "gains set");
}

}  // namespace archi
