// The supervisor alone, fed plain readings: each limit it judges, breached and held.
#include "supervisor.hpp"

#include <gtest/gtest.h>

#include <string>

#include "archi/model/workspace.hpp"
#include "archi/trajectory/paper_move.hpp"

namespace archi {
namespace {

constexpr double kDt = 0.0005;

/// A tick of the controller with the nacelle where it should be, at the paper's start pose.
ControlStep on_track() {
  ControlStep s;
  s.pose_valid = true;
  s.measured = kPaperMoveStart;
  return s;
}

struct SupervisorTest : ::testing::Test {
  MachineConfig config;
  CoreSettings settings;
  Supervisor supervisor{config, settings};
  DriveReadout in;
  MessageText why;

  /// `n` ticks with drive `drive` (0..3) moving at `speed` (m/s), the others still.
  void run(int n, int drive, double speed) {
    for (int i = 0; i < n; ++i) {
      in.position[drive] += speed * kDt;
      supervisor.observe(in.position, on_track(), kDt);
    }
  }
  FaultCode check(const ControlStep& step = on_track(), int degraded_drive = -1) {
    why = MessageText{};
    return supervisor.check(in, step, degraded_drive, why);
  }
  std::string text() const { return std::string(why.view()); }
};

TEST_F(SupervisorTest, ADriveFasterThanItsLimitOverTheWindowIsOverspeed) {
  const double limit = config.machine.limits.drive_speed;
  run(5, 2, 0.99 * limit);
  EXPECT_EQ(check(), FaultCode::none) << text();
  run(5, 2, 1.2 * limit);
  EXPECT_EQ(check(), FaultCode::drive_overspeed);
  EXPECT_NE(text().find("drive 3 at 3.00 m/s, above its limit of 2.50 m/s"), std::string::npos)
      << text();
}

TEST_F(SupervisorTest, DriveSpeedsAreJudgedOnlyOnceTheWindowIsFull) {
  const double fast = 2.0 * config.machine.limits.drive_speed;
  run(4, 0, fast);
  EXPECT_EQ(check(), FaultCode::none) << "four readings: the window is not full";
  run(1, 0, fast);
  EXPECT_EQ(check(), FaultCode::drive_overspeed);
  supervisor.restart_speed_window();
  run(4, 0, fast);
  EXPECT_EQ(check(), FaultCode::none) << "restarted: four readings again";
}

TEST_F(SupervisorTest, TheDriveADegradedStopRunsWithoutIsNotJudged) {
  run(5, 1, 2.0 * config.machine.limits.drive_speed);
  EXPECT_EQ(check(on_track(), 1), FaultCode::none) << text();
  EXPECT_EQ(check(on_track(), 0), FaultCode::drive_overspeed);
}

TEST_F(SupervisorTest, AFollowingErrorAboveItsLimitIsAFault) {
  const ControlSettings& c = config.control;
  ControlStep step = on_track();
  step.error =
      Pose(0.99 * c.following_error, -0.99 * c.following_error, 0.99 * c.following_error_theta);
  EXPECT_EQ(check(step), FaultCode::none) << text();
  step.error.y() = -1.2 * c.following_error;
  EXPECT_EQ(check(step), FaultCode::following_error);
  EXPECT_NE(text().find("mm, -6.00 mm, 1.98 deg) above (5.0 mm, 2.0 deg)"), std::string::npos)
      << text();
  step.error = Pose(0.0, 0.0, 1.01 * c.following_error_theta);
  EXPECT_EQ(check(step), FaultCode::following_error);
}

TEST_F(SupervisorTest, NoPoseFromTheEncodersIsPoseLost) {
  ControlStep step = on_track();
  step.pose_valid = false;
  EXPECT_EQ(check(step), FaultCode::pose_lost);
}

TEST_F(SupervisorTest, ANacelleOutsideTheWorkspaceIsAFault) {
  ControlStep step = on_track();
  step.measured = Pose(3.0, -0.5, 0.0);
  EXPECT_EQ(check(step), FaultCode::workspace);
  EXPECT_NE(text().find("the nacelle left the workspace"), std::string::npos) << text();
  step.measured = Pose(1.0, -0.9, 0.0);  // both joints deeper than the arms are long
  const WorkspaceCheck w = check_workspace(config.machine, step.measured);
  ASSERT_TRUE(w.has(WorkspaceViolation::unreachable) && !w.has(WorkspaceViolation::stroke));
  EXPECT_EQ(check(step), FaultCode::workspace) << "out of the arms' reach";
}

TEST_F(SupervisorTest, ABackendFaultIsADriveFaultUnlessItIsTheDegradedStopsOwn) {
  in.ok = false;
  in.faults = 4;
  in.failed_drives = 1u << 2;
  EXPECT_EQ(check(), FaultCode::drive_fault);
  EXPECT_NE(text().find("drive backend fault (bits 4)"), std::string::npos) << text();
  EXPECT_EQ(check(on_track(), 2), FaultCode::none) << text();
  EXPECT_EQ(check(on_track(), 1), FaultCode::drive_fault) << "another drive failed";
}

TEST_F(SupervisorTest, AGapAboveTheStallLimitIsALoopStall) {
  EXPECT_EQ(supervisor.check_gap(settings.stall_limit, why), FaultCode::none);
  EXPECT_EQ(supervisor.check_gap(1.01 * settings.stall_limit, why), FaultCode::loop_stalled);
  EXPECT_NE(text().find("loop stalled: 2.5 ms between two ticks (limit 2.5 ms)"), std::string::npos)
      << text();
}

TEST_F(SupervisorTest, TheNacelleIsAtRestOnceItsFilteredSpeedIsBelowTheThresholds) {
  EXPECT_TRUE(supervisor.at_rest());
  ControlStep moving = on_track();
  moving.measured_velocity = PoseRate(0.0, 2.0 * settings.rest_speed, 0.0);
  for (int i = 0; i < 100; ++i) supervisor.observe(in.position, moving, kDt);
  EXPECT_FALSE(supervisor.at_rest());
  for (int i = 0; i < 100; ++i) supervisor.observe(in.position, on_track(), kDt);
  EXPECT_TRUE(supervisor.at_rest());
  moving.measured_velocity = PoseRate(0.0, 0.0, 2.0 * settings.rest_angular_speed);
  for (int i = 0; i < 100; ++i) supervisor.observe(in.position, moving, kDt);
  EXPECT_FALSE(supervisor.at_rest()) << "turning";
  // A pose the forward model could not find says nothing about speed: counted as still.
  moving.pose_valid = false;
  for (int i = 0; i < 100; ++i) supervisor.observe(in.position, moving, kDt);
  EXPECT_TRUE(supervisor.at_rest());
}

TEST_F(SupervisorTest, PositionIsTheLastReadingObserved) {
  run(3, 3, 1.0);
  EXPECT_EQ(supervisor.position(), in.position);
}

}  // namespace
}  // namespace archi
