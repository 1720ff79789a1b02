#include "core.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "archi/model/kinematics.hpp"
#include "archi/model/workspace.hpp"
#include "drive_guard.hpp"

namespace archi {

Core::Core(const MachineConfig& config, DriveIo& drives, SharedAreas shared, Planner& planner,
           LogRing& log, const CoreSettings& settings)
    : config_(config),
      settings_(settings),
      drives_(drives),
      shared_(shared),
      planner_(planner),
      log_(log),
      controller_(config.machine, config.control),
      jog_(settings.jog),
      supervisor_(config_, settings_),
      client_watch_(shared, log, settings.console_timeout),
      homing_(settings.start_homed),
      publisher_(shared.core),
      replies_(shared.core, publisher_),
      plans_(planner, replies_, config_.control),
      gate_(config_, settings_) {
  drives_.set_enabled(false);
  drives_.write(DriveForces::Zero());
  const DriveReadout in = drives_.read();
  const std::optional<Pose> start =
      forward_kinematics(config_.machine.geometry, in.position, settings_.pose_hint);
  const Pose pose = start.value_or(settings_.pose_hint);
  controller_.reset(pose);
  step_.pose_valid = start.has_value();
  step_.measured = pose;
  setpoint_ = Setpoint{pose, PoseRate::Zero(), PoseRate::Zero()};
  hold_ = pose;
  copy_text(realtime_text_, "not real-time: set-up not done");
  copy_text(work_offsets_text_, "not kept: this core has no state file");
}

void Core::set_realtime(const RealtimeSetup& setup) {
  realtime_ = setup.realtime();
  copy_text(realtime_text_, setup.description);
  publisher_.status_changed();
}

void Core::keep_work_offsets(const WorkOffsets& table, WorkOffsetStore* store,
                             std::string_view note) {
  work_offsets_ = table;
  offset_store_ = store;
  copy_text(work_offsets_text_, note);
  publisher_.status_changed();
}

void Core::log(std::string_view text) { log_.post(text, now_ns_); }

void Core::tick(const TickTiming& timing) {
  if (tick_ == 0) start_ns_ = timing.wake_ns;
  now_ns_ = timing.wake_ns;
  now_ = static_cast<double>(timing.wake_ns - start_ns_) * 1e-9;
  // On hardware the drives move in wall-clock time: the controller, the trajectory and the
  // velocity estimates use the true period (a stall beyond the limit latches a fault in
  // watch_period). The simulated plant advances one nominal period per write, whatever the
  // wall clock did: there the nominal period is the true one.
  const double period = config_.control.period;
  const double dt = settings_.measured_period && timing.period_ns > 0
                        ? static_cast<double>(timing.period_ns) * 1e-9
                        : period;
  shared_.core.header.core_heartbeat.store(tick_, std::memory_order_release);
  shared_.core.header.core_heartbeat_ns.store(monotonic_ns(), std::memory_order_release);

  readout_ = drives_.read();
  raw_position_ = readout_.position;
  readout_.position = home_.corrected(raw_position_);
  // The external chain removed the power: the drives are cut this tick (no ramp is possible).
  if (readout_.estop && (drives_enabled_ || state_ != CoreState::fault)) {
    latch(FaultCode::estop, "external e-stop chain open: drives off; close the chain, then reset");
  }
  watch_drives(dt);
  watch_period(timing);
  watch_client();
  poll_estop();
  take_plan_results();
  read_commands();
  advance_homing();
  setpoint_ = advance(dt);
  step_ = controller_.step(readout_.position, setpoint_, dt);
  supervise(readout_, dt);
  written_ = DriveForces::Zero();
  if (drives_enabled_) {
    const GuardedForces guarded =
        guard_drive_forces(step_.forces, config_.machine.limits.drive_force);
    if (!guarded.finite) {
      latch(FaultCode::command_guard,
            "the controller computed a non-finite drive force: zero written, drives cut");
    } else {
      written_ = guarded.forces;
    }
  }
  update_spindle();
  drives_.write(written_);

  const std::int64_t compute_ns = monotonic_ns() - timing.wake_ns;
  // A tick is late if it woke a period late or its work ended past the next grid instant.
  const auto period_ns = std::llround(period * 1e9);
  const bool overrun = timing.overrun || timing.wake_latency_ns + compute_ns > period_ns;
  stats_.add(timing.wake_latency_ns, compute_ns, timing.period_ns, overrun);
  publish(timing, compute_ns);
  ++tick_;
}

void Core::watch_period(const TickTiming& timing) {
  // After a late tick the encoder window spans a gap of another length: start it again.
  if (timing.overrun) supervisor_.restart_speed_window();
  if (!drives_enabled_ || tick_ == 0) return;
  Text t;
  const double gap = static_cast<double>(timing.period_ns) * 1e-9;
  if (supervisor_.check_gap(gap, t) == FaultCode::none) return;
  log(t.view());
  begin_stop(StopReason::loop_stalled, FaultCode::loop_stalled, t.view());
}

void Core::begin_shutdown(std::string_view why) {
  if (shutting_down_) return;
  shutting_down_ = true;
  Text t;
  t << why << ": stopping the machine along its path, then drives off, then exit";
  log(t.view());
  begin_stop(StopReason::shutdown);
}

void Core::shutdown() {
  drives_enabled_ = false;
  drives_.set_enabled(false);
  update_spindle();
  drives_.write(DriveForces::Zero());
  if (state_ != CoreState::fault) state_ = CoreState::disabled;
  source_ = Source::measured;
  publisher_.publish_status([this](StatusSnapshot& st) { fill_status(st); });
}

// ---------------------------------------------------------------- watching ---

void Core::watch_client() {
  const ClientWatch::Findings found = client_watch_.watch(now_ns_, state_);
  if (found.changed) publisher_.status_changed();
  if (found.lost) begin_stop(StopReason::console_lost, FaultCode::console_lost, found.why.view());
}

void Core::poll_estop() {
  if (client_watch_.estop_requested(now_ns_)) begin_stop(StopReason::estop);
}

// ------------------------------------------------------------------ motion ---

Setpoint Core::advance(double dt) {
  switch (source_) {
    case Source::measured: {
      // Drives off: follow the machine, so that enabling holds it where it is.
      const Pose here = step_.pose_valid ? step_.measured : setpoint_.pose;
      return Setpoint{here, PoseRate::Zero(), PoseRate::Zero()};
    }
    case Source::hold:
      return Setpoint{hold_, PoseRate::Zero(), PoseRate::Zero()};
    case Source::jog:
      return advance_jog(dt);
    case Source::trajectory:
      return advance_trajectory(dt);
  }
  return setpoint_;
}

Setpoint Core::advance_jog(double dt) {
  if (now_ >= jog_lease_end_) jog_.stop();
  // Keep the pose where the jog would come to rest inside the workspace: if one more step
  // would put it outside, stop now (the current one was checked on the previous tick).
  Jog probe = jog_;
  probe.step(dt);
  const Pose ahead = probe.stopping_pose() +
                     Pose(probe.setpoint().velocity.array().sign() * settings_.jog_margin.array());
  if (!probe.commanded().isZero(0.0) && !check_workspace(config_.machine, ahead).ok()) {
    jog_.stop();
    if (!jog_at_boundary_) log("jog stopped at the workspace boundary");
    jog_at_boundary_ = true;
  }
  Setpoint s = jog_.step(dt);
  if (jog_.at_rest() && state_ == CoreState::jogging) {
    state_ = CoreState::enabled;
    hold_at(s.pose);
    publisher_.status_changed();
  }
  return s;
}

void Core::start_trajectory(SegmentWindow segments, int count, bool program, double feed_limit) {
  trajectory_ =
      TrajectoryFollower(segments, count, program, feed_limit, std::min(feed_override_, feed_limit),
                         program && program_.more());
}

void Core::extend_program(double feed_limit, bool more) {
  TrajectoryFollower& tr = trajectory_;
  const bool running = source_ == Source::trajectory && tr.program && program_.under_way();
  if (running && tr.extend(program_.checked(), feed_limit, more, feed_override_)) {
    if (state_ == CoreState::moving && program_.state() == ProgramState::running)
      tr.feed_target = granted_feed();
    log("program queue refilled: resuming");
  }
}

void Core::end_program_run() {
  if (program_.run_ended()) log("the streamed program is unloaded: load it again to run it again");
}

// Single block: from feed f at a constant rate r the trajectory covers f²/(2r) before it rests,
// so the ramp starts once the block's rest R is within f²/(2·rate) (and one tick), at
// r = f²/(2R) ≤ rate, the rate the plan check covered; r is recomputed every tick. The last
// block ends at rest anyway. A streamed program that runs dry holds the same way at the end
// of its checked segments (starvation_ramp).
double Core::feed_ramp_rate(double dt) {
  TrajectoryFollower& tr = trajectory_;
  if (stop_reason_ == StopReason::degraded) return degraded_.ramp_rate();
  const double rate = config_.control.feed_ramp_rate();
  if (state_ != CoreState::moving) return rate;  // a stop ramps at the full rate
  bool ran_dry = false;
  const double starving = tr.starvation_ramp(dt, rate, ran_dry);
  if (ran_dry) {
    program_.ran_dry();
    publisher_.status_changed();
    log("program queue ran dry: holding at the end of the checked segments until more arrive");
  }
  const double f = tr.feed;
  if (!tr.block_stop) {
    if (!single_block_ || !tr.program || program_.state() != ProgramState::running ||
        tr.block_end >= tr.count || tr.block_end == tr.released_block_end ||
        tr.to_block_end() > f * f / (2.0 * rate) + f * dt)
      return starving > 0.0 ? starving : rate;
    tr.block_stop = true;
    tr.stop_at = tr.block_end;
    tr.feed_target = 0.0;
    program_.pause();
    publisher_.status_changed();
    log("single block: pausing at the end of its block");
  }
  // Past it by a fraction of a tick's travel once the feed is nearly 0: the rest at full rate.
  const double rest = tr.index < tr.stop_at ? tr.to_block_end() : 0.0;
  const double block = rest > 0.0 ? std::min(rate, f * f / (2.0 * rest)) : rate;
  return std::max(block, starving);
}

Setpoint Core::advance_trajectory(double dt) {
  TrajectoryFollower& tr = trajectory_;
  Setpoint s = tr.advance(dt, feed_ramp_rate(dt));
  if (!tr.done()) return s;
  if (state_ == CoreState::moving) {
    state_ = CoreState::enabled;
    if (tr.program) end_program_run();
    log(tr.program ? "program done" : "move done");
    if (homing_.step() == Homing::to_safe_pose) end_homing("homed, at the safe pose");
  }
  hold_at(s.pose);
  publisher_.status_changed();
  return s;
}

void Core::update_spindle() {
  const TrajectoryFollower& tr = trajectory_;
  const bool running = state_ == CoreState::moving && source_ == Source::trajectory && tr.program &&
                       tr.index < tr.count && drives_enabled_;
  const Segment* segment = running ? &tr.segments[tr.index] : nullptr;
  const bool on = segment && segment->spindle == Spindle::clockwise;
  const double rpm = on ? segment->spindle_rpm : 0.0;
  if (on == spindle_on_ && rpm == spindle_rpm_) return;
  spindle_on_ = on;
  spindle_rpm_ = rpm;
  drives_.set_spindle(on);
  publisher_.status_changed();
  Text t;
  if (on) {
    t << "spindle on (M3 S";
    t.fixed(rpm, 0) << ")";
  } else {
    t << "spindle off";
  }
  log(t.view());
}

void Core::hold_at(const Pose& pose) {
  hold_ = pose;
  source_ = Source::hold;
}

// ------------------------------------------------------------------ homing ---

void Core::end_homing(std::string_view text) {
  homing_.end(text);
  log(text);
  publisher_.status_changed();
}

void Core::advance_homing() {
  const HomingSettings& h = config_.homing;
  switch (homing_.step()) {
    case Homing::idle:
    case Homing::to_safe_pose:
      return;
    case Homing::seeking: {
      jog_lease_end_ = now_ + 1.0;  // the core renews its own search
      const bool found = home_.observe(readout_, raw_position_);
      const HomingSequence::Seek seek =
          homing_.seek(found, step_.measured.x(), jog_at_boundary_, h.travel, home_);
      if (seek == HomingSequence::Seek::searching) return;
      jog_.stop();
      if (seek == HomingSequence::Seek::failed) log(homing_.text());
      publisher_.status_changed();
      return;
    }
    case Homing::settling: {
      if (state_ != CoreState::enabled || !supervisor_.at_rest()) return;
      // The references were taken on the raw readings: the correction maps raw to true.
      home_.take(h.switch_position);
      readout_.position = home_.corrected(raw_position_);
      const Pose safe(h.safe_pose[0], h.safe_pose[1], h.safe_pose[2]);
      const std::optional<Pose> pose =
          forward_kinematics(config_.machine.geometry, readout_.position, safe);
      if (!pose || !check_workspace(config_.machine, *pose).ok()) {
        home_.forget();
        readout_.position = raw_position_;
        end_homing(
            "homing failed: the references give no pose inside the workspace (check "
            "homing.switch_position_m)");
        return;
      }
      homing_.referenced();
      controller_.reset(*pose);
      step_.measured = *pose;
      step_.pose_valid = true;
      supervisor_.restart_speed_window();
      hold_at(*pose);
      setpoint_ = Setpoint{*pose, PoseRate::Zero(), PoseRate::Zero()};
      const double distance = std::hypot(safe.x() - pose->x(), safe.y() - pose->y());
      PlanRequest r;
      r.sequence = 0;  // the core's own move: its answer is for nobody
      r.kind = CommandKind::move;
      r.profile = Profile::sine_ramp;
      r.from = to_wire(*pose);
      r.to = to_wire(safe);
      r.duration = std::max(
          1.0, std::max(2.0 * distance / h.move_speed, 2.0 * std::abs(safe.z() - pose->z()) / 0.2));
      Text t;
      t << "homed (corrections ";
      for (int i = 0; i < kDrives; ++i)
        t.fixed(home_.correction()[i] * 1000.0, 3) << (i < 3 ? ", " : " mm); ");
      if (plans_.submit(r, asked_now())) {
        t << "to the safe pose";
        homing_.to_safe_pose(t.view());
        log(t.view());
        publisher_.status_changed();
      } else {
        t << "planner busy: move to the safe pose";
        end_homing(t.view());
      }
      return;
    }
  }
}

// ------------------------------------------------------------- supervision ---

void Core::supervise(const DriveReadout& in, double dt) {
  supervisor_.observe(in.position, step_, dt);
  if (stop_reason_ == StopReason::degraded && step_.pose_valid)
    degraded_.add_travel(step_.measured_velocity, dt);
  if (drives_enabled_) {
    Text t;
    if (const FaultCode f = supervisor_.check(in, step_, degraded_.drive(), t);
        f != FaultCode::none)
      latch(f, t.view());
  }

  if (state_ == CoreState::stopping) {
    const bool source_still = source_ == Source::hold || source_ == Source::measured ||
                              (source_ == Source::jog && jog_.at_rest()) ||
                              (source_ == Source::trajectory && trajectory_.feed == 0.0);
    if (source_still && supervisor_.at_rest()) {
      finish_stop();
    } else if (now_ - stop_started_ > settings_.stop_timeout) {
      log("controlled stop not at rest in time: drives cut");
      finish_stop(false);
    }
  }
}

void Core::begin_stop(StopReason reason) {
  if (reason == StopReason::estop)
    begin_stop(reason, FaultCode::estop, "requested by an operator; reset to clear");
  else
    begin_stop(reason, FaultCode::none, {});
}

void Core::begin_stop(StopReason reason, FaultCode fault, std::string_view text) {
  const bool latching = fault != FaultCode::none;
  if (latching && fault_ == FaultCode::none) {
    fault_ = fault;
    copy_text(fault_text_, text);
  }
  cancel_plan("cancelled: a stop came before the plan check ended; nothing moved");
  if (homing_.active())
    end_homing(homing_.homed() ? "homed; the move to the safe pose was stopped"
                               : "homing stopped: not homed");
  publisher_.status_changed();
  switch (state_) {
    case CoreState::disabled:
    case CoreState::fault:
      if (latching) state_ = CoreState::fault;
      return;
    case CoreState::stopping:
      // A fault or a shutdown during a program stop still ends with the drives off.
      if (reason != StopReason::program_stop && stop_reason_ == StopReason::program_stop)
        stop_reason_ = reason;
      return;
    case CoreState::enabled:
      break;
    case CoreState::jogging:
      jog_.stop();
      break;
    case CoreState::moving:
      trajectory_.feed_target = 0.0;
      trajectory_.block_stop = false;  // a stop ramps at the full rate
      break;
  }
  state_ = CoreState::stopping;
  stop_reason_ = reason;
  stop_started_ = now_;
}

void Core::finish_stop(bool rested) {
  if (stop_reason_ == StopReason::degraded) end_degraded_stop(rested);
  if (stop_reason_ == StopReason::program_stop) {
    state_ = CoreState::enabled;
    hold_at(setpoint_.pose);
    log("stopped, holding");
  } else {
    drives_enabled_ = false;
    drives_.set_enabled(false);
    state_ = fault_ == FaultCode::none ? CoreState::disabled : CoreState::fault;
    source_ = Source::measured;
    log("controlled stop done: drives off");
  }
  end_program_run();
  stop_reason_ = StopReason::none;
  publisher_.status_changed();
}

void Core::latch(FaultCode fault, std::string_view text) {
  if (fault_ == FaultCode::none || fault_ == FaultCode::estop ||
      fault_ == FaultCode::console_lost || fault_ == FaultCode::loop_stalled ||
      stop_reason_ == StopReason::degraded) {
    // A hard fault during a controlled stop replaces the stop's reason: it is what cut the drives.
    fault_ = fault;
    copy_text(fault_text_, text);
  }
  log(text);
  cancel_plan("cancelled: a fault cut the drives");
  if (homing_.active())
    end_homing(homing_.homed() ? "homed; a fault stopped the move to the safe pose"
                               : "homing stopped by a fault: not homed");
  drives_enabled_ = false;
  drives_.set_enabled(false);
  state_ = CoreState::fault;
  source_ = Source::measured;
  stop_reason_ = StopReason::none;
  end_program_run();
  publisher_.status_changed();
}

// ---------------------------------------------------------------- publish ---

void Core::publish(const TickTiming& timing, std::int64_t compute_ns) {
  TelemetrySample s;
  s.tick = tick_;
  s.time = now_;
  s.desired = to_wire(setpoint_.pose);
  s.desired_velocity = to_wire(setpoint_.velocity);
  s.measured = to_wire(step_.measured);
  s.measured_velocity = to_wire(step_.measured_velocity);
  s.error = to_wire(step_.error);
  s.drive_position = to_wire(supervisor_.position());
  s.drive_force = to_wire(written_);
  s.wrench = to_wire(step_.wrench);
  s.internal_force = step_.distribution.internal;
  s.feed = source_ == Source::trajectory ? trajectory_.feed : 0.0;
  std::uint32_t flags = 0;
  if (drives_enabled_) flags |= kDrivesEnabled;
  if (step_.saturated) flags |= kSaturated;
  if (step_.distribution.wrench_infeasible) flags |= kWrenchInfeasible;
  if (!step_.pose_valid) flags |= kPoseInvalid;
  if (jog_at_boundary_) flags |= kJogAtBoundary;
  if (realtime_) flags |= kRealtime;
  if (client_watch_.holder() != 0) flags |= kClientAttached;
  if (spindle_on_) flags |= kSpindleOn;
  s.flags = flags;
  s.state = state_;
  s.fault = fault_;
  s.strategy = controller_.strategy();
  s.program_line = (source_ == Source::trajectory && trajectory_.index < trajectory_.count)
                       ? trajectory_.segments[trajectory_.running_segment()].source_line
                       : -1;
  publisher_.publish(s, timing, compute_ns, [this](StatusSnapshot& st) { fill_status(st); });
}

void Core::fill_status(StatusSnapshot& st) const {
  st.tick = tick_;
  st.uptime = now_;
  st.state = state_;
  st.fault = fault_;
  st.realtime = realtime_;
  st.drives_enabled = drives_enabled_;
  std::memcpy(st.fault_text, fault_ == FaultCode::none ? "" : fault_text_,
              fault_ == FaultCode::none ? 1 : sizeof st.fault_text);
  std::memcpy(st.realtime_text, realtime_text_, sizeof st.realtime_text);
  copy_text(st.plant, drives_.name());
  st.plant_kind = settings_.plant;
  st.pose = to_wire(step_.measured);
  st.velocity = to_wire(step_.measured_velocity);
  st.setpoint = to_wire(setpoint_.pose);
  st.drive_force = to_wire(written_);
  st.strategy = controller_.strategy();
  st.preload = controller_.preload();
  st.kp = controller_.settings().kp;
  st.kd = controller_.settings().kd;
  st.feed_override = feed_override_;
  st.single_block = single_block_;
  st.feed_limit = state_ == CoreState::moving && source_ == Source::trajectory
                      ? trajectory_.feed_limit
                      : (program_.state() == ProgramState::ready ? program_.feed_limit() : 1.0);
  st.jog_max_velocity = to_wire(settings_.jog.max_velocity);
  program_.fill_status(st);
  const bool running =
      source_ == Source::trajectory && trajectory_.program && trajectory_.index < trajectory_.count;
  st.program_segment = running ? trajectory_.running_segment() : -1;
  st.program_line = running ? trajectory_.segments[trajectory_.running_segment()].source_line : -1;
  st.loop = stats_.summary();
  st.commands_accepted = replies_.accepted();
  st.commands_rejected = replies_.rejected();
  st.client_pid = client_watch_.pid();
  st.rejected_client_version = client_watch_.rejected_version();
  st.period = config_.control.period;
  homing_.fill_status(st);
  st.work_offsets = work_offsets_;
  st.spindle_on = spindle_on_;
  st.spindle_rpm = spindle_rpm_;
  const DriveReadout& in = readout_;
  st.inputs = DriveInputs{.amplifier_fault_wired = in.amplifier_fault_wired,
                          .amplifier_fault = in.amplifier_fault,
                          .limit_wired = in.limit_wired,
                          .limit = in.limit_active,
                          .home_wired = in.home_wired,
                          .home = in.home_active,
                          .encoder_fault_wired = in.encoder_fault_wired,
                          .encoder_lost = in.encoder_lost,
                          .estop_chain_wired = in.estop_wired,
                          .estop_chain_open = in.estop};
  if (offset_store_ && offset_store_->failures() > 0)
    copy_text(st.work_offsets_text,
              "NOT SAVED: the state file could not be written (see the core's log); the offsets "
              "are lost when the core stops");
  else
    std::memcpy(st.work_offsets_text, work_offsets_text_, sizeof st.work_offsets_text);
}

}  // namespace archi
