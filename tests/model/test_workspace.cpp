// The workspace check (docs/model.md "Singular or forbidden"): every named case is refused
// and described, the paper's move and full turns of θ are accepted.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "archi/model/kinematics.hpp"
#include "archi/model/workspace.hpp"

namespace archi {
namespace {

using V = WorkspaceViolation;

std::uint32_t bits(V v) { return static_cast<std::uint32_t>(v); }

// The pose is refused for exactly `violation`, at `sub_robot`, and described in `words`.
void expect_refused(const Machine& m, const Pose& x, V violation, int sub_robot,
                    const std::string& words) {
  const WorkspaceCheck check = check_workspace(m, x);
  EXPECT_FALSE(check.ok()) << x.transpose();
  EXPECT_EQ(check.violations, bits(violation)) << x.transpose() << ": " << check.describe();
  EXPECT_EQ(check.first(), violation);
  EXPECT_EQ(check.sub_robot, sub_robot) << x.transpose();
  EXPECT_NE(check.describe().find(words), std::string::npos)
      << "'" << check.describe() << "' does not say '" << words << "'";
}

const std::string kA = "sub-robot A (drives 1, 2)", kB = "sub-robot B (drives 3, 4)";

TEST(Workspace, AcceptsThePapersMoveAndFullTurns) {
  const Machine m;
  EXPECT_TRUE(check_workspace(m, Pose(0.95, -0.5, kPi / 2)).ok())
      << check_workspace(m, Pose(0.95, -0.5, kPi / 2)).describe();
  EXPECT_TRUE(check_workspace(m, Pose(1.35, -0.65, 0.0)).ok())
      << check_workspace(m, Pose(1.35, -0.65, 0.0)).describe();
  for (double theta = -4.0 * kPi; theta <= 4.0 * kPi; theta += 0.01) {
    const WorkspaceCheck check = check_workspace(m, Pose(1.15, -0.55, theta));
    EXPECT_TRUE(check.ok()) << "θ = " << theta << ": " << check.describe();
    EXPECT_EQ(check.describe(), "inside the workspace");
    EXPECT_EQ(check.first(), V::none);
    EXPECT_LT((check.q - *inverse_kinematics(m.geometry, Pose(1.15, -0.55, theta))).norm(), 1e-15);
  }
}

TEST(Workspace, RefusesNonFinitePoses) {
  const Machine m;
  for (const Pose& x :
       {Pose(NAN, -0.5, 0.0), Pose(1.0, NAN, 0.0), Pose(1.0, -0.5, NAN), Pose(INFINITY, -0.5, 0.0),
        Pose(1.0, -INFINITY, 0.0), Pose(1.0, -0.5, INFINITY)})
    expect_refused(m, x, V::non_finite, -1, "not a finite number");
}

TEST(Workspace, RefusesWhatTheArmsCannotReach) {
  const Machine m;
  // Both joints 0.9 m deep, below 0.88 m arms; then θ = ±90° puts only one joint out of reach.
  const WorkspaceCheck both = check_workspace(m, Pose(1.0, -0.9, 0.0));
  EXPECT_TRUE(both.has(V::unreachable));
  EXPECT_EQ(both.first(), V::unreachable);
  EXPECT_EQ(both.sub_robot, 0);
  EXPECT_NE(both.describe().find("out of reach"), std::string::npos) << both.describe();
  const WorkspaceCheck a = check_workspace(m, Pose(1.0, -0.84, kPi / 2));  // B12 at −0.895
  EXPECT_TRUE(a.has(V::unreachable));
  EXPECT_EQ(a.sub_robot, 0);
  EXPECT_NE(a.describe().find("out of reach: the arms of " + kA), std::string::npos)
      << a.describe();
  const WorkspaceCheck b = check_workspace(m, Pose(1.0, -0.84, -kPi / 2));  // B34 at −0.895
  EXPECT_TRUE(b.has(V::unreachable));
  EXPECT_EQ(b.sub_robot, 1);
  EXPECT_NE(b.describe().find("out of reach: the arms of " + kB), std::string::npos)
      << b.describe();
}

// With θ = ±90° the two joints are 0.11 m apart in depth, so one sub-robot can be outside a
// limit while the other is inside; x = 0.72 or 1.38 puts one drive just past its stroke.
TEST(Workspace, RefusesEachDriveBeyondItsStroke) {
  const Machine m;
  const Pose beyond[kDrives] = {Pose(0.72, -0.5, -kPi / 2), Pose(1.38, -0.5, -kPi / 2),
                                Pose(0.72, -0.5, kPi / 2), Pose(1.38, -0.5, kPi / 2)};
  for (int i = 0; i < kDrives; ++i) {
    const WorkspaceCheck check = check_workspace(m, beyond[i]);
    const DrivePositions q = *inverse_kinematics(m.geometry, beyond[i]);
    for (int j = 0; j < kDrives; ++j)
      EXPECT_EQ(q(j) < m.limits.stroke[j].min || q(j) > m.limits.stroke[j].max, i == j)
          << "drive " << j + 1 << " at " << q(j) << " for the case of drive " << i + 1;
    EXPECT_EQ(check.violations, bits(V::stroke)) << check.describe();
    EXPECT_EQ(check.drive, i);
    const std::string words = "drive " + std::to_string(i + 1) + " beyond its stroke";
    EXPECT_NE(check.describe().find(words), std::string::npos) << check.describe();
  }
}

TEST(Workspace, RefusesFlatArms) {
  const Machine m;  // below 15°: joints shallower than 0.88·sin 15° = 0.228 m
  expect_refused(m, Pose(1.0, -0.25, -kPi / 2), V::arms_flat, 0, "arms of " + kA + " nearly flat");
  expect_refused(m, Pose(1.0, -0.25, kPi / 2), V::arms_flat, 1, "arms of " + kB + " nearly flat");
  const WorkspaceCheck above = check_workspace(m, Pose(1.0, 0.1, 0.0));  // above the rails
  EXPECT_TRUE(above.has(V::arms_flat)) << above.describe();
}

TEST(Workspace, RefusesVerticalArms) {
  const Machine m;  // above 75°: joints deeper than 0.88·sin 75° = 0.850 m
  expect_refused(m, Pose(1.05, -0.81, kPi / 2), V::arms_vertical, 0,
                 "arms of " + kA + " nearly vertical");
  expect_refused(m, Pose(1.05, -0.81, -kPi / 2), V::arms_vertical, 1,
                 "arms of " + kB + " nearly vertical");
}

// With the default limits the arms turn vertical before two drives meet (2·0.88·cos 75° =
// 0.46 m > 0.25 m), so this needs a machine with longer drive bodies.
TEST(Workspace, RefusesDrivesTooClose) {
  Machine m;
  m.limits.drive_body_length = 0.9;
  // B12 0.805 m deep: q2 − q1 = 0.711 m; B34 0.695 m deep: q4 − q3 = 1.08 m.
  expect_refused(m, Pose(1.0, -0.75, kPi / 2), V::drives_too_close, 0,
                 "drives of " + kA + " closer than their body length");
  expect_refused(m, Pose(1.0, -0.75, -kPi / 2), V::drives_too_close, 1,
                 "drives of " + kB + " closer than their body length");
  EXPECT_TRUE(check_workspace(Machine{}, Pose(1.0, -0.75, kPi / 2)).ok());
}

TEST(Workspace, ReportsEveryViolationThatApplies) {
  Machine m;
  m.limits.drive_body_length = 1.2;
  const WorkspaceCheck check = check_workspace(m, Pose(1.0, -0.82, 0.0));  // 68.8°: spacing 0.64 m
  EXPECT_EQ(check.violations, bits(V::drives_too_close));
  const WorkspaceCheck many = check_workspace(m, Pose(0.3, -0.86, 0.0));
  EXPECT_TRUE(many.has(V::arms_vertical));
  EXPECT_TRUE(many.has(V::drives_too_close));
  EXPECT_TRUE(many.has(V::stroke));
  EXPECT_EQ(many.first(), V::arms_vertical);
  const std::string text = many.describe();
  EXPECT_NE(text.find("vertical"), std::string::npos) << text;
  EXPECT_NE(text.find("body length"), std::string::npos) << text;
  EXPECT_NE(text.find("stroke"), std::string::npos) << text;
}

}  // namespace
}  // namespace archi
