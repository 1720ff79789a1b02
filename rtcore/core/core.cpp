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
      supervisor_(config_, settings_),
      client_watch_(shared, log, settings.console_timeout),
      jog_(settings.jog, config_.machine, settings.jog_margin),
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
}

void Core::set_realtime(const RealtimeSetup& setup) {
  realtime_ = setup.realtime();
  copy_text(realtime_text_, setup.description);
  publisher_.status_changed();
}

void Core::keep_work_offsets(const WorkOffsets& table, WorkOffsetStore* store,
                             std::string_view note) {
  work_offsets_.keep(table, store, note);
  publisher_.status_changed();
}

void Core::log(std::string_view text) { log_.post(text, clock_.now_ns()); }

void Core::tick(const TickTiming& timing) {
  clock_.wake(timing.wake_ns);
  // On hardware the drives move in wall-clock time: the controller, the trajectory and the
  // velocity estimates use the true period (a stall beyond the limit latches a fault in
  // watch_period). The simulated plant advances one nominal period per write, whatever the
  // wall clock did: there the nominal period is the true one.
  const double period = config_.control.period;
  const double dt = settings_.measured_period && timing.period_ns > 0
                        ? static_cast<double>(timing.period_ns) * 1e-9
                        : period;
  shared_.core.header.core_heartbeat.store(clock_.tick(), std::memory_order_release);
  shared_.core.header.core_heartbeat_ns.store(monotonic_ns(), std::memory_order_release);

  readout_ = drives_.read();
  raw_position_ = readout_.position;
  readout_.position = home_.corrected(raw_position_);
  // The external chain removed the power: the drives are cut this tick (no ramp is possible).
  if (readout_.estop && (states_.drives_enabled() || states_.state() != CoreState::fault)) {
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
  if (states_.drives_enabled()) {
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
  clock_.tick_done();
}

void Core::watch_period(const TickTiming& timing) {
  // After a late tick the encoder window spans a gap of another length: start it again.
  if (timing.overrun) supervisor_.restart_speed_window();
  if (!states_.drives_enabled() || clock_.first_tick()) return;
  Text t;
  const double gap = static_cast<double>(timing.period_ns) * 1e-9;
  if (supervisor_.check_gap(gap, t) == FaultCode::none) return;
  log(t.view());
  begin_stop(StopReason::loop_stalled, FaultCode::loop_stalled, t.view());
}

void Core::begin_shutdown(std::string_view why) {
  if (!states_.begin_shutdown()) return;
  Text t;
  t << why << ": stopping the machine along its path, then drives off, then exit";
  log(t.view());
  begin_stop(StopReason::shutdown);
}

void Core::shutdown() {
  states_.shut_down();
  drives_.set_enabled(false);
  update_spindle();
  drives_.write(DriveForces::Zero());
  source_ = Source::measured;
  publisher_.publish_status([this](StatusSnapshot& st) { fill_status(st); });
}

// ---------------------------------------------------------------- watching ---

void Core::watch_client() {
  const ClientWatch::Findings found = client_watch_.watch(clock_.now_ns(), states_.state());
  if (found.changed) publisher_.status_changed();
  if (found.lost) begin_stop(StopReason::console_lost, FaultCode::console_lost, found.why.view());
}

void Core::poll_estop() {
  if (client_watch_.estop_requested(clock_.now_ns())) begin_stop(StopReason::estop);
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
  bool reached_boundary = false;
  Setpoint s = jog_.advance(dt, clock_.now(), reached_boundary);
  if (reached_boundary) log("jog stopped at the workspace boundary");
  if (jog_.at_rest() && states_.state() == CoreState::jogging) {
    states_.motion_ended();
    hold_at(s.pose);
    publisher_.status_changed();
  }
  return s;
}

void Core::start_trajectory(SegmentWindow segments, int count, bool program, double feed_limit) {
  trajectory_ = TrajectoryFollower(segments, count, program, feed_limit, feed_.granted(feed_limit),
                                   program && program_.more());
}

void Core::extend_program(double feed_limit, bool more) {
  TrajectoryFollower& tr = trajectory_;
  const bool running = source_ == Source::trajectory && tr.program && program_.under_way();
  if (running && tr.extend(program_.checked(), feed_limit, more, feed_.override_asked())) {
    if (states_.state() == CoreState::moving && program_.state() == ProgramState::running)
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
  if (states_.stop_reason() == StopReason::degraded) return degraded_.ramp_rate();
  const double rate = config_.control.feed_ramp_rate();
  if (states_.state() != CoreState::moving) return rate;  // a stop ramps at the full rate
  bool ran_dry = false;
  const double starving = tr.starvation_ramp(dt, rate, ran_dry);
  if (ran_dry) {
    program_.ran_dry();
    publisher_.status_changed();
    log("program queue ran dry: holding at the end of the checked segments until more arrive");
  }
  const double f = tr.feed;
  if (!tr.block_stop) {
    if (!feed_.single_block() || !tr.program || program_.state() != ProgramState::running ||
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
  if (states_.state() == CoreState::moving) {
    states_.motion_ended();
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
  const bool running = states_.state() == CoreState::moving && source_ == Source::trajectory &&
                       tr.program && tr.index < tr.count && states_.drives_enabled();
  Text t;
  if (!spindle_.update(running ? &tr.segments[tr.index] : nullptr, t)) return;
  drives_.set_spindle(spindle_.on());
  publisher_.status_changed();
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
      jog_.renew(clock_.now() + 1.0);  // the core renews its own search
      const bool found = home_.observe(readout_, raw_position_);
      const HomingSequence::Seek seek =
          homing_.seek(found, step_.measured.x(), jog_.at_boundary(), h.travel, home_);
      if (seek == HomingSequence::Seek::searching) return;
      jog_.stop();
      if (seek == HomingSequence::Seek::failed) log(homing_.text());
      publisher_.status_changed();
      return;
    }
    case Homing::settling: {
      if (states_.state() != CoreState::enabled || !supervisor_.at_rest()) return;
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
  if (states_.stop_reason() == StopReason::degraded && step_.pose_valid)
    degraded_.add_travel(step_.measured_velocity, dt);
  if (states_.drives_enabled()) {
    Text t;
    if (const FaultCode f = supervisor_.check(in, step_, degraded_.drive(), t);
        f != FaultCode::none)
      latch(f, t.view());
  }

  if (states_.state() == CoreState::stopping) {
    const bool source_still = source_ == Source::hold || source_ == Source::measured ||
                              (source_ == Source::jog && jog_.at_rest()) ||
                              (source_ == Source::trajectory && trajectory_.feed == 0.0);
    if (source_still && supervisor_.at_rest()) {
      finish_stop();
    } else if (states_.stop_overdue(clock_.now(), settings_.stop_timeout)) {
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
  const StateMachine::Interrupt interrupt = states_.begin_stop(reason, fault, text, clock_.now());
  cancel_plan("cancelled: a stop came before the plan check ended; nothing moved");
  if (homing_.active())
    end_homing(homing_.homed() ? "homed; the move to the safe pose was stopped"
                               : "homing stopped: not homed");
  publisher_.status_changed();
  switch (interrupt) {
    case StateMachine::Interrupt::nothing:
      return;
    case StateMachine::Interrupt::jog:
      jog_.stop();
      return;
    case StateMachine::Interrupt::motion:
      trajectory_.stop();
      return;
  }
}

void Core::finish_stop(bool rested) {
  if (states_.stop_reason() == StopReason::degraded) end_degraded_stop(rested);
  if (states_.finish_stop()) {
    hold_at(setpoint_.pose);
    log("stopped, holding");
  } else {
    drives_.set_enabled(false);
    source_ = Source::measured;
    log("controlled stop done: drives off");
  }
  end_program_run();
  publisher_.status_changed();
}

void Core::latch(FaultCode fault, std::string_view text) {
  states_.latch(fault, text);
  log(text);
  cancel_plan("cancelled: a fault cut the drives");
  if (homing_.active())
    end_homing(homing_.homed() ? "homed; a fault stopped the move to the safe pose"
                               : "homing stopped by a fault: not homed");
  drives_.set_enabled(false);
  source_ = Source::measured;
  end_program_run();
  publisher_.status_changed();
}

// ---------------------------------------------------------------- publish ---

void Core::publish(const TickTiming& timing, std::int64_t compute_ns) {
  TelemetrySample s;
  s.tick = clock_.tick();
  s.time = clock_.now();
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
  if (states_.drives_enabled()) flags |= kDrivesEnabled;
  if (step_.saturated) flags |= kSaturated;
  if (step_.distribution.wrench_infeasible) flags |= kWrenchInfeasible;
  if (!step_.pose_valid) flags |= kPoseInvalid;
  if (jog_.at_boundary()) flags |= kJogAtBoundary;
  if (realtime_) flags |= kRealtime;
  if (client_watch_.holder() != 0) flags |= kClientAttached;
  if (spindle_.on()) flags |= kSpindleOn;
  s.flags = flags;
  s.state = states_.state();
  s.fault = states_.fault();
  s.strategy = controller_.strategy();
  s.program_line = (source_ == Source::trajectory && trajectory_.index < trajectory_.count)
                       ? trajectory_.segments[trajectory_.running_segment()].source_line
                       : -1;
  publisher_.publish(s, timing, compute_ns, [this](StatusSnapshot& st) { fill_status(st); });
}

void Core::fill_status(StatusSnapshot& st) const {
  st.tick = clock_.tick();
  st.uptime = clock_.now();
  states_.fill_status(st);
  st.realtime = realtime_;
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
  feed_.fill_status(st);
  st.feed_limit = states_.state() == CoreState::moving && source_ == Source::trajectory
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
  work_offsets_.fill_status(st);
  spindle_.fill_status(st);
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
}

}  // namespace archi
