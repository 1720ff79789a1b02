#include "comparison_runner.hpp"

#include <algorithm>
#include <cmath>

#include "archi/motion/fastest_motion.hpp"
#include "archi/protocol/command.hpp"
#include "archi/trajectory/path.hpp"
#include "machine_link.hpp"
#include "qt_text.hpp"
#include "strategy_panel.hpp"

namespace archi::console {
namespace {

constexpr double kSettle_s = 0.3;      // at rest before each run: the strategy blend is over
constexpr double kTail_s = 0.15;       // recorded after the motion ends: the errors settle
constexpr double kToStartSpeed = 0.3;  // m/s, peak
constexpr double kToStartTurnRate = radians(180.0);  // rad/s, peak

}  // namespace

void measure(StrategyRun& run) {
  run.peak_force_N = run.peak_error_x_mm = run.peak_error_y_mm = run.peak_error_theta_deg = 0.0;
  for (const TelemetrySample& s : run.samples) {
    for (double f : s.drive_force) run.peak_force_N = std::max(run.peak_force_N, std::abs(f));
    run.peak_error_x_mm = std::max(run.peak_error_x_mm, std::abs(s.error[0]) * 1000.0);
    run.peak_error_y_mm = std::max(run.peak_error_y_mm, std::abs(s.error[1]) * 1000.0);
    run.peak_error_theta_deg = std::max(run.peak_error_theta_deg, std::abs(degrees(s.error[2])));
  }
}

std::array<double, kStrategies> fastest_cycle_times(const MachineConfig& config) {
  std::array<double, kStrategies> times{};
  const Segment path = paper_move_segment();  // its duration and law are the planner's
  for (int i = 0; i < kStrategies; ++i) {
    ControlSettings control = config.control;
    control.strategy = static_cast<Strategy>(i);
    try {
      const FastestMotion m =
          fastest_motion(config.machine, control, path, config.path.smoothing_time);
      times[static_cast<std::size_t>(i)] = m.verdict.ok ? m.duration() : 0.0;
    } catch (const FeedPlanError&) {
      times[static_cast<std::size_t>(i)] = 0.0;  // no feed can follow it (out of reach)
    }
  }
  return times;
}

ComparisonRunner::ComparisonRunner(MachineLink& link, QObject* parent)
    : QObject(parent), link_(link) {
  connect(&link_, &MachineLink::statusChanged, this, &ComparisonRunner::step);
  connect(&link_, &MachineLink::connectionChanged, this, [this](bool up) {
    if (!up && running()) fail("the core was lost");
  });
}

bool ComparisonRunner::at_rest() const { return link_.status().state == CoreState::enabled; }

bool ComparisonRunner::start(std::vector<Segment> motion, double preload_N, QString* error) {
  auto refuse = [&](const QString& why) {
    if (error) *error = why;
    return false;
  };
  if (running()) return refuse("a comparison is already running");
  if (motion.empty()) return refuse("nothing to run: the motion is empty");
  if (!link_.connected()) return refuse("no core: " + link_.down_reason());
  if (!at_rest()) return refuse("enable the machine and let it come to rest first");
  motion_ = std::move(motion);
  preload_ = preload_N;
  operator_strategy_ = link_.status().strategy;
  operator_preload_ = link_.status().preload;
  runs_.clear();
  index_ = 0;
  begin_strategy();
  return running();
}

void ComparisonRunner::cancel(const QString& why) {
  if (running()) fail(why);
}

void ComparisonRunner::fail(const QString& why) {
  phase_ = Phase::idle;
  ++attempt_;  // replies still on their way belong to no run
  restore_strategy();
  emit finished(false, why);
}

void ComparisonRunner::restore_strategy() {
  if (link_.connected())
    link_.send(Command::select_strategy(operator_strategy_, operator_preload_));
}

void ComparisonRunner::begin_strategy() {
  const auto strategy = static_cast<Strategy>(index_);
  emit progress(QString("%1 (%2 of %3): to the start pose")
                    .arg(strategy_title(strategy))
                    .arg(index_ + 1)
                    .arg(kStrategies));
  phase_ = Phase::waiting;
  const std::uint64_t attempt = ++attempt_;
  link_.send(Command::select_strategy(strategy, strategy == Strategy::two_arm ? preload_ : 0.0),
             this, [this, attempt](const CommandReply& chosen) {
               if (attempt != attempt_ || phase_ != Phase::waiting) return;  // cancelled meanwhile
               if (!chosen.accepted) return fail("strategy refused: " + qt_text(chosen.message()));
               go_to_start();
             });
}

void ComparisonRunner::go_to_start() {
  const Pose from = from_wire(link_.status().setpoint);
  const Pose start = motion_.front().start;
  phase_clock_.start();
  seen_motion_ = false;
  if ((start - from).cwiseAbs().maxCoeff() < 1e-5) {
    phase_ = Phase::settle;
    return;
  }
  phase_ = Phase::to_start;
  const double duration =
      std::max(0.5, duration_for_speed(line_segment(from, start, 1.0, Profile::quintic),
                                       kToStartSpeed, kToStartTurnRate));
  phase_timeout_s_ = duration + 3.0;
  const std::uint64_t attempt = attempt_;
  link_.send(Command::move(start, duration, Profile::quintic), this,
             [this, attempt](const CommandReply& moved) {
               if (attempt != attempt_ || !running()) return;
               if (!moved.accepted) fail("move to the start refused: " + qt_text(moved.message()));
             });
}

void ComparisonRunner::send_motion() {
  StrategyRun run;
  run.strategy = static_cast<Strategy>(index_);
  runs_.push_back(std::move(run));
  emit progress(QString("%1 (%2 of %3): running")
                    .arg(strategy_title(runs_.back().strategy))
                    .arg(index_ + 1)
                    .arg(kStrategies));
  // The samples are collected from now on: the machine is at rest, so the first moving
  // sample is this motion's, even when it comes before the reply.
  phase_ = Phase::sending;
  seen_motion_ = false;
  const std::uint64_t attempt = ++attempt_;
  auto started = [this, attempt](const CommandReply& r) {
    if (attempt != attempt_ || phase_ != Phase::sending) return;
    if (!r.accepted) return fail("the motion was refused: " + qt_text(r.message()));
    phase_ = Phase::run;
    phase_clock_.start();
    phase_timeout_s_ = motion_duration(motion_) + 3.0;
  };
  if (motion_.size() == 1 && motion_.front().kind == SegmentKind::line &&
      motion_.front().source_line < 0) {
    const Segment& s = motion_.front();
    link_.send(Command::move(s.end, s.duration, s.profile), this, started);
  } else {
    // A program: load it, then start it.
    link_.send_program(motion_, this, [this, attempt, started](const CommandReply& r) {
      if (attempt != attempt_ || phase_ != Phase::sending) return;
      if (!r.accepted) return fail("the motion was refused: " + qt_text(r.message()));
      link_.send(Command::make(CommandKind::program_start), this, started);
    });
  }
}

void ComparisonRunner::step() {
  if (phase_ == Phase::idle) return;
  const StatusSnapshot& status = link_.status();
  if (status.state == CoreState::fault)
    return fail("the core faulted: " + qt_text(status.fault_message()));
  const double elapsed = static_cast<double>(phase_clock_.elapsed()) / 1000.0;

  if (phase_ == Phase::waiting) return;
  if (phase_ == Phase::sending || phase_ == Phase::run || phase_ == Phase::tail) {
    StrategyRun& run = runs_.back();
    for (const TelemetrySample& s : link_.last_batch()) {
      if (s.state == CoreState::moving && !seen_motion_) {
        seen_motion_ = true;
        run.motion_start_s = s.time;
      }
      if (seen_motion_) run.samples.push_back(s);
    }
  }
  switch (phase_) {
    case Phase::to_start:
      if (status.state == CoreState::moving) seen_motion_ = true;
      if (seen_motion_ && at_rest()) {
        phase_ = Phase::settle;
        phase_clock_.start();
      } else if (elapsed > phase_timeout_s_) {
        fail("the machine did not reach the start pose in time");
      }
      break;
    case Phase::settle:
      if (at_rest() && elapsed >= kSettle_s) send_motion();
      break;
    case Phase::run:
      if (seen_motion_ && at_rest() && status.program != ProgramState::running) {
        phase_ = Phase::tail;
        phase_clock_.start();
      } else if (elapsed > phase_timeout_s_) {
        fail("the motion did not finish in time");
      }
      break;
    case Phase::tail:
      if (elapsed >= kTail_s) {
        measure(runs_.back());
        if (++index_ < kStrategies) {
          begin_strategy();
        } else {
          phase_ = Phase::idle;
          restore_strategy();
          emit finished(true, "comparison done");
        }
      }
      break;
    case Phase::idle:
    case Phase::waiting:
    case Phase::sending:
      break;
  }
}

}  // namespace archi::console
