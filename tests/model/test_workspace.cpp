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

// The slacks, against check_workspace itself: from a pose inside, finite steps in one
// direction until the check refuses; the slack of the limit it names is, at the last pose
// accepted, no more than one step's change from zero, and at the first refused below zero.
struct Walk {
  WorkspaceSlack last_ok, refused;
  WorkspaceCheck check;
  int steps = 0;
};
Walk walk_until_refused(const Machine& m, Pose x, const Pose& step) {
  Walk w;
  for (; w.steps < 100000; ++w.steps) {
    w.check = check_workspace(m, x);
    const auto slack = workspace_slack(m, x);
    EXPECT_TRUE(slack.has_value()) << x.transpose();
    if (!w.check.ok()) {
      w.refused = *slack;
      return w;
    }
    w.last_ok = *slack;
    x += step;
  }
  ADD_FAILURE() << "never refused";
  return w;
}

TEST(WorkspaceSlack, StrokeSlackIsTheDistanceAlongXToTheStrokesEnd) {
  const Machine m;
  // A translation along x moves every drive by as much: drive 1 reaches its minimum first.
  constexpr double kStep = 1e-5;
  const Pose start(0.95, -0.5, kPi / 2);
  const auto slack = workspace_slack(m, start);
  ASSERT_TRUE(slack);
  const Walk w = walk_until_refused(m, start, Pose(-kStep, 0.0, 0.0));
  EXPECT_EQ(w.check.violations, bits(V::stroke)) << w.check.describe();
  EXPECT_EQ(w.check.drive, slack->drive);
  EXPECT_NEAR(slack->stroke, w.steps * kStep, kStep);
  EXPECT_GE(w.last_ok.stroke, 0.0);
  EXPECT_LT(w.refused.stroke, 0.0);
  EXPECT_GT(slack->stroke, 0.05);  // a real distance, not a coincidence at the boundary
}

TEST(WorkspaceSlack, ArmAngleSlackReachesZeroWhereTheCheckRefusesFlatAndVerticalArms) {
  const Machine m;
  constexpr double kStep = 1e-5;
  for (const double dy : {kStep, -kStep}) {  // up: the arms flatten; down: they turn vertical
    const Pose start(1.05, -0.55, 0.3);
    const auto slack = workspace_slack(m, start);
    ASSERT_TRUE(slack);
    const Walk w = walk_until_refused(m, start, Pose(0.0, dy, 0.0));
    const V expected = dy > 0 ? V::arms_flat : V::arms_vertical;
    EXPECT_EQ(w.check.violations, bits(expected)) << w.check.describe();
    EXPECT_EQ(w.last_ok.arm_flat, dy > 0);
    EXPECT_EQ(w.check.sub_robot, w.last_ok.arm / 2);
    // One step of 10 µm turns an arm of 0.88 m by less than 2·10⁻⁵ rad here.
    EXPECT_GE(w.last_ok.arm_angle, 0.0);
    EXPECT_LT(w.last_ok.arm_angle, 4e-5);
    EXPECT_LT(w.refused.arm_angle, 0.0);
    EXPECT_GT(slack->arm_angle, radians(5.0));
    EXPECT_EQ(near_limit(w.last_ok, WorkspaceMargin{}),
              dy > 0 ? NearLimit::arms_flat : NearLimit::arms_vertical);
  }
}

TEST(WorkspaceSlack, SpacingSlackReachesZeroWhereTheCheckRefusesDrivesTooClose) {
  Machine m;
  m.limits.drive_body_length = 0.9;  // as RefusesDrivesTooClose: the drives meet first
  constexpr double kStep = 1e-5;
  const Pose start(1.0, -0.6, kPi / 2);
  const Walk w = walk_until_refused(m, start, Pose(0.0, -kStep, 0.0));
  EXPECT_EQ(w.check.violations, bits(V::drives_too_close)) << w.check.describe();
  EXPECT_EQ(w.check.sub_robot, w.last_ok.sub_robot);
  EXPECT_GE(w.last_ok.spacing, 0.0);
  EXPECT_LT(w.last_ok.spacing, 4e-5);
  EXPECT_LT(w.refused.spacing, 0.0);
}

TEST(WorkspaceSlack, IsNegativeExactlyWhereTheCheckRefuses) {
  Machine m;
  m.limits.drive_body_length = 0.7;  // every kind of limit somewhere on the grid
  int refused = 0, accepted = 0;
  for (double theta = -kPi; theta <= kPi; theta += kPi / 6)
    for (double x = -0.1; x <= 2.2; x += 0.023)
      for (double y = -0.9; y <= 0.0; y += 0.017) {
        const Pose p(x, y, theta);
        const WorkspaceCheck check = check_workspace(m, p);
        const auto slack = workspace_slack(m, p);
        if (!slack) {
          EXPECT_TRUE(check.has(V::unreachable)) << p.transpose();
          continue;
        }
        EXPECT_EQ(slack->stroke < 0.0, check.has(V::stroke)) << p.transpose();
        EXPECT_EQ(slack->spacing < 0.0, check.has(V::drives_too_close)) << p.transpose();
        EXPECT_EQ(slack->arm_angle < 0.0, check.has(V::arms_flat) || check.has(V::arms_vertical))
            << p.transpose();
        ++(check.ok() ? accepted : refused);
      }
  EXPECT_GT(accepted, 1000);
  EXPECT_GT(refused, 1000);
  EXPECT_FALSE(workspace_slack(m, Pose(NAN, -0.5, 0.0)));
  EXPECT_FALSE(workspace_slack(m, Pose(1.0, -0.95, 0.0)));  // out of the arms' reach
}

TEST(WorkspaceSlack, NearLimitIsTheOneThatUsedMostOfItsMargin) {
  WorkspaceSlack s;
  s.stroke = 0.015;  // 3/4 of its 20 mm margin left
  s.drive = 1;
  s.arm_angle = radians(2.0);  // 2/3 of its 3° left: the nearer
  s.arm = 2;
  s.arm_flat = true;
  s.spacing = 0.5;
  s.sub_robot = 0;
  const WorkspaceMargin margin;
  EXPECT_EQ(near_limit(s, margin), NearLimit::arms_flat);
  s.stroke = 0.005;
  EXPECT_EQ(near_limit(s, margin), NearLimit::stroke);
  EXPECT_EQ(describe_near(s, NearLimit::stroke, Limits{}),
            "drive 2 5.0 mm from the end of its stroke");
  EXPECT_EQ(describe_near(s, NearLimit::arms_flat, Limits{}),
            "arms of sub-robot B (drives 3, 4) 2.0° from flat (15.0°)");
  s.stroke = s.arm_angle = s.spacing = 1.0;
  EXPECT_EQ(near_limit(s, margin), NearLimit::none);
  EXPECT_EQ(describe_near(s, NearLimit::none, Limits{}), "");
  // A margin of zero marks nothing of its kind, even at the limit itself.
  s.stroke = 0.0;
  EXPECT_EQ(near_limit(s, WorkspaceMargin{0.0, margin.arm_angle, margin.spacing}), NearLimit::none);
}

}  // namespace
}  // namespace archi
