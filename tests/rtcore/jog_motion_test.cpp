// The jog as the core runs it, alone: it runs while its lease lasts, stops short of the
// workspace boundary (and says so once), and a new velocity may leave the boundary.
#include "jog_motion.hpp"

#include <gtest/gtest.h>

#include "archi/config/machine_config.hpp"
#include "archi/model/workspace.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "core_settings.hpp"

namespace archi {
namespace {

constexpr double kDt = 0.0005;

struct JogMotionTest : ::testing::Test {
  MachineConfig config;
  CoreSettings settings;
  JogMotion jog{settings.jog, config.machine, settings.jog_margin};
  double now = 0.0;
  int boundary_reports = 0;

  Setpoint run(int ticks) {
    Setpoint s;
    for (int i = 0; i < ticks; ++i) {
      bool reached = false;
      s = jog.advance(kDt, now, reached);
      if (reached) ++boundary_reports;
      now += kDt;
    }
    return s;
  }
};

TEST_F(JogMotionTest, ItRunsWhileItsLeaseLastsThenStops) {
  jog.start(kPaperMoveStart);
  EXPECT_TRUE(jog.at_rest());
  jog.command(PoseRate(0.05, 0.0, 0.0), 0.2);
  Setpoint s = run(380);  // 0.19 s
  EXPECT_GT(s.velocity.x(), 0.049) << "at speed within its lease";
  EXPECT_FALSE(jog.at_rest());
  s = run(200);
  EXPECT_TRUE(jog.at_rest()) << "its lease ran out";
  EXPECT_EQ(s.velocity.x(), 0.0);
  EXPECT_GT(s.pose.x(), kPaperMoveStart.x() + 0.009);
  EXPECT_EQ(boundary_reports, 0);
}

TEST_F(JogMotionTest, ARenewedLeaseKeepsItGoing) {
  jog.start(kPaperMoveStart);
  jog.command(PoseRate(0.05, 0.0, 0.0), 0.2);
  run(380);
  jog.renew(0.5);
  const Setpoint s = run(200);
  EXPECT_GT(s.velocity.x(), 0.049);
}

TEST_F(JogMotionTest, AZeroVelocityStopsIt) {
  jog.start(kPaperMoveStart);
  jog.command(PoseRate(0.05, 0.0, 0.0), 10.0);
  run(100);
  jog.command(PoseRate::Zero(), 10.0);
  run(200);
  EXPECT_TRUE(jog.at_rest());
}

TEST_F(JogMotionTest, ItStopsInsideTheWorkspaceShortOfItsBoundaryAndSaysSoOnce) {
  jog.start(kPaperMoveStart);
  jog.command(PoseRate(0.25, 0.0, 0.0), 100.0);
  Setpoint s;
  int ticks = 0;
  for (; ticks < 40000 && !jog.at_boundary(); ++ticks) s = run(1);
  ASSERT_TRUE(jog.at_boundary()) << "a jog along +x meets the boundary within 20 s";
  s = run(2000);
  EXPECT_TRUE(jog.at_rest());
  EXPECT_EQ(boundary_reports, 1);
  EXPECT_TRUE(check_workspace(config.machine, s.pose).ok());
  const Pose margin_ahead(settings.jog_margin.x(), 0.0, 0.0);  // along its velocity only
  EXPECT_TRUE(check_workspace(config.machine, s.pose + margin_ahead).ok())
      << "it rests at least the margin short of the boundary";
  EXPECT_GT(s.pose.x(), kPaperMoveStart.x() + 0.05) << "it went some way first";

  // The jog stopped: the same velocity again is a new command, checked again, and stops again
  // within a step of where it rested.
  jog.command(PoseRate(0.25, 0.0, 0.0), 200.0);
  EXPECT_FALSE(jog.at_boundary());
  const Setpoint again = run(200);
  EXPECT_TRUE(jog.at_boundary());
  EXPECT_NEAR(again.pose.x(), s.pose.x(), 0.25 * kDt);
  EXPECT_TRUE(check_workspace(config.machine, again.pose + margin_ahead).ok());
  EXPECT_EQ(boundary_reports, 2);

  jog.command(PoseRate(-0.05, 0.0, 0.0), 200.0);
  EXPECT_FALSE(jog.at_boundary()) << "a new velocity may leave the boundary";
  const Setpoint away = run(400);
  EXPECT_LT(away.pose.x(), s.pose.x());
  EXPECT_FALSE(jog.at_boundary());
}

TEST_F(JogMotionTest, AStartLeavesTheBoundary) {
  jog.start(kPaperMoveStart);
  jog.command(PoseRate(0.25, 0.0, 0.0), 100.0);
  for (int ticks = 0; ticks < 40000 && !jog.at_boundary(); ++ticks) run(1);
  ASSERT_TRUE(jog.at_boundary());
  jog.start(kPaperMoveStart);
  EXPECT_FALSE(jog.at_boundary());
  EXPECT_TRUE(jog.at_rest());
}

}  // namespace
}  // namespace archi
