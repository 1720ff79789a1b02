// The degraded stop (docs/design.md "Stops and faults") against real archi-rtcore processes on
// the simulated Comedi board: each drive failing in turn (amplifier fault, then encoder lost)
// during a move through the middle of the workspace, the nacelle brought to rest on its path
// by the three others; cut at once with the option off, and where the three drives would be
// poorly conditioned. Where the nacelle rests is judged from the board's true carriages through
// the forward model, never from what the core believes. Each run prints what it measured
// ("[measured] ...") for the README's fault matrix; nothing asserts wall-clock speed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>

#include "archi/model/kinematics.hpp"
#include "process_harness.hpp"
#include "sim_board_files.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;
using test::BoardState;
using test::collect;
using test::connect_when_up;
using test::ctl;
using test::holding;
using test::SimBoard;
using test::wait_status;

// θ = 0: every drive's null-vector component is 0.5 along the whole move, so each one may fail.
const Pose kFrom{0.95, -0.5, 0.0};
const Pose kTo{1.35, -0.65, 0.0};
constexpr double kMoveTime = 0.6;    ///< s: peak 1.07 m/s
constexpr double kFaultSpeed = 0.7;  ///< m/s: the fault comes once the nacelle is this fast
constexpr double kPeriod = 0.0005;   ///< s per tick

bool drives_on(const TelemetrySample& s) { return (s.flags & kDrivesEnabled) != 0; }

/// The wiring of the default file with the encoders' fault outputs on free inputs, and the
/// degraded stop on or off.
std::string config_text(bool degraded_stop) {
  return std::string("[hardware.inputs]\nencoder_fault = [25, 26, 27, 28]\n[safety]\n") +
         "degraded_stop = " + (degraded_stop ? "true" : "false") + "\n";
}

/// A homed core on the simulated board, holding at `at`.
class DegradedCore {
 public:
  DegradedCore(bool degraded_stop, const Pose& at) : file_(config_text(degraded_stop), ".toml") {
    shm_ = test::unique_shm_name();
    process_ = std::make_unique<test::Process>(
        test::binary("archi-rtcore"),
        std::vector<std::string>{"--shm-name", shm_, "--plant", "comedi-sim", "--config",
                                 file_.path()});
    core_.emplace(connect_when_up(shm_));
    EXPECT_TRUE(core_->enable().accepted);
    EXPECT_TRUE(wait_status(*core_, 5s, holding));
    home();
    go_to(at);
  }
  CoreClient& core() { return *core_; }
  SimBoard& board() { return board_; }

  /// Homes with archi-ctl, as an operator does, and takes the channel back.
  void home() {
    core_->detach(Detach::let_motion_finish);
    core_.reset();
    const auto [rc, out] = ctl(shm_, {"home"});
    EXPECT_EQ(rc, 0) << out;
    core_.emplace(connect_when_up(shm_));
    EXPECT_TRUE(wait_status(*core_, 10s, holding));
  }

  /// Moves to `pose` (after clearing the injection and a latched fault) and holds there.
  void go_to(const Pose& pose) {
    board_.inject("");
    if (core_->status().fault != FaultCode::none) {
      ASSERT_TRUE(wait_status(*core_, 5s, [](const StatusSnapshot& s) {
        return test::speed(s) < 0.005 && s.state == CoreState::fault;
      }));
      ASSERT_TRUE(
          wait_status(*core_, 2s, [&](const StatusSnapshot&) { return core_->reset().accepted; }));
      ASSERT_TRUE(
          wait_status(*core_, 2s, [&](const StatusSnapshot&) { return core_->enable().accepted; }));
      ASSERT_TRUE(wait_status(*core_, 5s, holding)) << process_->output();
    }
    if ((from_wire(core_->status().setpoint) - pose).norm() < 1e-9) return;
    const CommandReply r = core_->move_to(pose, 2.0);
    ASSERT_TRUE(r.accepted) << r.message();
    ASSERT_TRUE(wait_status(*core_, 10s, [&](const StatusSnapshot& s) {
      return holding(s) && (from_wire(s.setpoint) - pose).norm() < 1e-9;
    }));
  }

 private:
  SimBoard board_;  // before the core: its files are named in the core's environment
  test::TempFile file_;
  std::string shm_;
  std::unique_ptr<test::Process> process_;
  std::optional<CoreClient> core_;
};

/// What one fault during a move did.
struct FaultRun {
  std::vector<TelemetrySample> samples;  ///< from the move's start to drives off (or the limit)
  std::size_t fault = 0;                 ///< index of the first sample with the fault latched
  std::size_t off = 0;                   ///< of the first with the drives off after it
  std::string text;                      ///< the latched fault's text at the end
  std::optional<Pose> start;             ///< the true pose before the move, from the board
  std::optional<Pose> rest;              ///< the true pose at rest, from the board's carriages
};

/// The true pose of the board's carriages (written at least every 10 ticks) once the board has
/// gone past `tick`, through the forward model next to `near`.
std::optional<Pose> true_pose(SimBoard& board, std::uint64_t tick, const Pose& near) {
  BoardState b;
  EXPECT_TRUE(test::wait_until(3s, [&] {
    b = board.state();
    return b.board_tick > tick;
  }));
  const DrivePositions q(b.q[0], b.q[1], b.q[2], b.q[3]);
  return forward_kinematics(Geometry{}, q, near);
}

/// Moves to `target` in `duration`, injects `control` once `when` holds for a sample (and
/// `then`, if any, once a sample shows the fault latched), and follows until the drives are off
/// and the nacelle at rest.
FaultRun fault_during_move(DegradedCore& m, const Pose& target, double duration,
                           const std::string& control,
                           const std::function<bool(const TelemetrySample&)>& when,
                           const std::string& then = {}) {
  CoreClient& core = m.core();
  FaultRun run;
  const StatusSnapshot before = core.status();
  run.start = true_pose(m.board(), before.tick + 20, from_wire(before.pose));
  core.skip_telemetry();
  const CommandReply r = core.move_to(target, duration);
  EXPECT_TRUE(r.accepted) << r.message();
  bool injected = false, second = then.empty();
  run.samples = collect(core, 10s, [&](const TelemetrySample& s) {
    if (!injected && s.state == CoreState::moving && when(s)) {
      m.board().inject(control);
      injected = true;
    }
    if (injected && !second && s.fault != FaultCode::none) {
      m.board().inject(then);
      second = true;
    }
    return injected && s.fault != FaultCode::none && !drives_on(s);
  });
  EXPECT_TRUE(injected) << "the move never met the moment of the fault";
  const auto fault =
      std::find_if(run.samples.begin(), run.samples.end(),
                   [](const TelemetrySample& s) { return s.fault != FaultCode::none; });
  EXPECT_NE(fault, run.samples.end()) << "no fault latched after '" << control << "'";
  if (fault == run.samples.end()) return run;
  run.fault = static_cast<std::size_t>(fault - run.samples.begin());
  run.off = run.samples.size() - 1;
  EXPECT_FALSE(drives_on(run.samples[run.off]));
  EXPECT_TRUE(
      wait_status(core, 5s, [](const StatusSnapshot& s) { return test::speed(s) < 0.002; }));
  run.text = std::string(core.status().fault_message());
  // The true carriages some ticks later (all four are true there, whatever the core read).
  run.rest =
      true_pose(m.board(), run.samples.back().tick + 100, from_wire(run.samples.back().measured));
  EXPECT_EQ(m.board().state().enable, 0) << "the board's amplifiers are still powered";
  return run;
}

/// Distance (m) of `p`'s centre from the line through a and b.
double off_line(const Pose& p, const Pose& a, const Pose& b) {
  const Eigen::Vector2d d = (b - a).head<2>().normalized();
  const Eigen::Vector2d r = (p - a).head<2>();
  return std::abs(d.x() * r.y() - d.y() * r.x());
}

/// How far along the line from a to b `p` lies (m).
double along_line(const Pose& p, const Pose& a, const Pose& b) {
  return (b - a).head<2>().normalized().dot((p - a).head<2>());
}

void expect_degraded_stop(DegradedCore& m, int drive, const std::string& kind) {
  const std::string control = kind + "=" + std::to_string(drive);
  const FaultRun run = fault_during_move(m, kTo, kMoveTime, control, [](const TelemetrySample& s) {
    return test::speed(s) > kFaultSpeed;
  });
  ASSERT_TRUE(run.rest.has_value() && run.start.has_value()) << control;
  const TelemetrySample& at_fault = run.samples[run.fault];
  const auto i = static_cast<std::size_t>(drive - 1);
  double peak = 0.0, worst_error = 0.0;
  bool failed_commanded = false;
  for (std::size_t n = run.fault; n < run.off; ++n) {
    const TelemetrySample& s = run.samples[n];
    EXPECT_EQ(s.state, CoreState::stopping) << control << ", tick " << s.tick;
    EXPECT_TRUE(drives_on(s)) << control << ": the degraded stop keeps three drives on";
    failed_commanded = failed_commanded || s.drive_force[i] != 0.0;
    for (std::size_t d = 0; d < 4; ++d) peak = std::max(peak, std::abs(s.drive_force[d]));
    worst_error = std::max(worst_error, std::hypot(s.error[0], s.error[1]));
  }
  EXPECT_FALSE(failed_commanded) << control << ": the failed drive was commanded";
  EXPECT_LE(peak, 750.0);
  EXPECT_GT(run.off, run.fault + 20) << control << ": cut, not stopped along the path";
  // At rest on the path, past where the fault came, short of the target. The true path runs
  // from the true start (the homing's few µm of error shift it whole) along the move.
  const Pose& rest = *run.rest;
  const Pose& start = *run.start;
  const Pose end = start + (kTo - kFrom);
  const Pose fault_pose = from_wire(at_fault.measured);
  const double off_path = off_line(rest, start, end);
  const double theta_off = degrees(rest.z() - start.z());
  const double distance = along_line(rest, start, end) - along_line(fault_pose, kFrom, kTo);
  // With the four-drive distribution and one drive making no force the nacelle ends 27–57 µm
  // and 0.01–0.02° off, the tracking error near 0.4 mm.
  EXPECT_LT(off_path, 1.0e-5) << control << ": the nacelle left its path";
  EXPECT_LT(std::abs(theta_off), 0.005) << control << ": θ left its path";
  EXPECT_LT(worst_error, 1.5e-4) << control;
  EXPECT_GT(distance, 0.005) << control;
  EXPECT_LT(along_line(rest, start, end), along_line(end, start, end)) << control;
  // Latched, naming the drive and the three that stopped it.
  const char* kThree[] = {"2, 3, 4", "1, 3, 4", "1, 2, 4", "1, 2, 3"};
  EXPECT_EQ(m.core().status().fault, FaultCode::drive_fault);
  EXPECT_NE(run.text.find("drive " + std::to_string(drive) +
                          (kind == "amplifier_fault" ? " amplifier fault" : " encoder lost")),
            std::string::npos)
      << run.text;
  EXPECT_NE(run.text.find(std::string("degraded stop on drives ") + kThree[i] + ": at rest after"),
            std::string::npos)
      << run.text;
  EXPECT_FALSE(m.core().status().drives_enabled);
  std::cout << "[measured] " << control << " at " << test::speed(at_fault) * 1e3
            << " mm/s: at rest " << distance * 1e3 << " mm further along the path in "
            << static_cast<double>(run.off - run.fault) * kPeriod * 1e3 << " ms (drives off), "
            << off_path * 1e6 << " um off the path, theta " << theta_off << " deg; peak force "
            << peak << " N, tracking error up to " << worst_error * 1e3 << " mm; '" << run.text
            << "'\n";
}

TEST(ComediSimDegraded, EachDriveFailingInTurnStopsOnThePathOnTheThreeOthers) {
  DegradedCore m(true, kFrom);
  for (int drive = 1; drive <= 4; ++drive) {
    SCOPED_TRACE("drive " + std::to_string(drive));
    expect_degraded_stop(m, drive, "amplifier_fault");
    m.go_to(kFrom);
  }
}

// A lost encoder leaves the core not homed: a core of its own for each drive, homed from the
// park pose (homing again from where the stop ended would take minutes).
TEST(ComediSimDegraded, EachEncoderLostInTurnStopsOnThePathOnTheThreeOthers) {
  for (int drive = 1; drive <= 4; ++drive) {
    SCOPED_TRACE("drive " + std::to_string(drive));
    DegradedCore m(true, kFrom);
    expect_degraded_stop(m, drive, "encoder_lost");
    EXPECT_FALSE(m.core().status().homed) << "positions trusted after a lost encoder";
  }
}

TEST(ComediSimDegraded, WithTheOptionOffADriveFaultCutsTheDrivesAtOnce) {
  DegradedCore m(false, kFrom);
  const FaultRun run =
      fault_during_move(m, kTo, kMoveTime, "amplifier_fault=2",
                        [](const TelemetrySample& s) { return test::speed(s) > kFaultSpeed; });
  ASSERT_FALSE(run.samples.empty());
  EXPECT_EQ(run.off, run.fault) << "drives off in the tick that latched the fault";
  EXPECT_EQ(run.samples[run.fault].fault, FaultCode::drive_fault);
  EXPECT_NE(run.text.find("drives cut"), std::string::npos) << run.text;
  EXPECT_EQ(run.text.find("degraded"), std::string::npos) << run.text;
  // Cut, the nacelle coasts against the friction, off its path.
  ASSERT_TRUE(run.rest.has_value() && run.start.has_value());
  const Pose end = *run.start + (kTo - kFrom);
  const Pose fault_pose = from_wire(run.samples[run.fault].measured);
  std::cout << "[measured] degraded_stop = false, amplifier_fault=2 at "
            << test::speed(run.samples[run.fault]) * 1e3
            << " mm/s: drives off in the same tick; coasted "
            << (along_line(*run.rest, *run.start, end) - along_line(fault_pose, kFrom, kTo)) * 1e3
            << " mm, at rest " << off_line(*run.rest, *run.start, end) * 1e3
            << " mm off the path, theta " << degrees(run.rest->z() - run.start->z()) << " deg; '"
            << run.text << "'\n";
}

TEST(ComediSimDegraded, ASecondFaultDuringTheDegradedStopCutsTheDrives) {
  DegradedCore m(true, kFrom);
  const FaultRun run = fault_during_move(
      m, kTo, kMoveTime, "amplifier_fault=2",
      [](const TelemetrySample& s) { return test::speed(s) > kFaultSpeed; },
      "amplifier_fault=2 limit_switch=3");
  ASSERT_FALSE(run.samples.empty());
  const TelemetrySample& off = run.samples[run.off];
  EXPECT_GT(test::speed(off), 0.05) << "cut during the stop, not at its end";
  EXPECT_NE(
      run.text.find("during the degraded stop (drive 2 amplifier fault (bits 2)): drives cut"),
      std::string::npos)
      << run.text;
  std::cout << "[measured] limit switch 3 during the degraded stop on drives 1, 3, 4: drives cut "
            << static_cast<double>(run.off - run.fault) * kPeriod * 1e3 << " ms into it at "
            << test::speed(off) * 1e3 << " mm/s; '" << run.text << "'\n";
}

// The paper's move turns θ through 45°, where without drive 1 the three others are singular.
TEST(ComediSimDegraded, WhereTheThreeDrivesArePoorlyConditionedTheDrivesAreCut) {
  DegradedCore m(true, test::kStart);
  const FaultRun run =
      fault_during_move(m, test::kEnd, 1.2, "amplifier_fault=1",
                        [](const TelemetrySample& s) { return degrees(s.measured[2]) < 55.0; });
  ASSERT_FALSE(run.samples.empty());
  EXPECT_EQ(run.off, run.fault) << "drives off in the tick that latched the fault";
  EXPECT_NE(run.text.find("drives cut (no degraded stop: drives 2, 3, 4 poorly conditioned"),
            std::string::npos)
      << run.text;
  std::cout << "[measured] amplifier_fault=1 at theta "
            << degrees(run.samples[run.fault].measured[2])
            << " deg on the paper's move (1.2 s): drives off in the same tick; '" << run.text
            << "'\n";
}

}  // namespace
}  // namespace archi
