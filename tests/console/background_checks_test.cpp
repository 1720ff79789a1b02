// Checks run in the background, and one outdated by what the operator typed or loaded while
// it ran is never shown: the Move tab's verdict and plan, the Program tab's status and plan
// are only ever those of the inputs now in the tab. A long check (600 s of motion) runs while
// a short one is typed; every state the tab passes through on the way is looked at.
#include <set>

#include <gtest/gtest.h>

#include "archi/config/machine_config.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "move_planner.hpp"
#include "program_panel.hpp"
#include "qt_test_app.hpp"

namespace archi::console::testing {
namespace {

TEST(BackgroundChecks, AMoveCheckOutdatedByWhatIsTypedIsNeverShown) {
  qt_app();
  MovePlanner planner{MachineConfig{}};
  planner.set_start(kPaperMoveStart);
  planner.set_profile(Profile::quintic);
  planner.set_target(kPaperMoveEnd);
  ASSERT_TRUE(wait_until([&] { return !planner.checking(); }, 30000));
  planner.set_duration(600.0);  // seconds of checking on the planner's thread
  ASSERT_TRUE(planner.checking());
  planner.set_duration(3.0);  // typed while the 600 s move is checked
  std::set<double> shown;
  ASSERT_TRUE(wait_until(
      [&] {
        if (planner.plan()) shown.insert(planner.plan()->duration_s);
        return !planner.checking();
      },
      120000));
  ASSERT_TRUE(planner.plan()) << planner.verdict().toStdString();
  EXPECT_EQ(shown, std::set<double>{3.0}) << "the 600 s move's verdict was shown";
  EXPECT_FALSE(planner.verdict().contains("600")) << planner.verdict().toStdString();
}

TEST(BackgroundChecks, AProgramCheckOutdatedByANewProgramIsNeverShown) {
  qt_app();
  ProgramPanel panel{MachineConfig{}};
  panel.set_start(kPaperMoveStart);
  QString slow = "G21 G90 G61\nG0 X1150 Y-550 C0\n";  // G61: one segment per line
  for (int i = 0; i < 600; ++i) slow += QString("G1 X%1 F60\n").arg(i % 2 == 0 ? 1151 : 1150);
  ASSERT_TRUE(panel.load_text(slow + "M2\n", "slow.ngc"));  // 600 s of motion to check
  ASSERT_TRUE(panel.checking());
  ASSERT_TRUE(panel.load_text("G17 G21 G90\nG1 X1100 Y-550 C30 F3000\nG1 X1200 Y-600\nM2\n",
                              "two-lines.ngc"));
  std::set<QString> shown;
  ASSERT_TRUE(wait_until(
      [&] {
        shown.insert(panel.status_text());
        return !panel.checking();
      },
      120000));
  const QString final = panel.status_text();
  ASSERT_TRUE(final.startsWith("Ready")) << final.toStdString();
  for (const QString& s : shown)
    EXPECT_TRUE(s.startsWith("Checking") || s == final) << "shown on the way: " << s.toStdString();
  const CheckedProgram* plan = panel.checked_plan(kPaperMoveStart);
  ASSERT_NE(plan, nullptr);
  EXPECT_LT(plan->segments, 100u) << "the two lines' plan, not the 600 lines'";
}

}  // namespace
}  // namespace archi::console::testing
