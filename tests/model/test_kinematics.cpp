// Position models (paper II.2.1): the inverse model against docs/model.md's formulas, the
// forward models against the inverse one, and the 3-of-4 forward models on a perfect and
// an imperfect robot.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "archi/model/jacobian.hpp"
#include "archi/model/kinematics.hpp"
#include "random_cases.hpp"

namespace archi {
namespace {

constexpr std::array<DriveSet, 5> kSets = {DriveSet::all, DriveSet::without_1, DriveSet::without_2,
                                           DriveSet::without_3, DriveSet::without_4};

// The largest of the position error (m) and the angle error times the half width (m).
double pose_distance(const Geometry& g, const Pose& a, const Pose& b) {
  return std::max((a.head<2>() - b.head<2>()).norm(), g.half_width * std::abs(a.z() - b.z()));
}

TEST(InverseKinematics, IsThePapersModel) {
  const Geometry g;
  const double l = g.arm_length[0], d = g.half_width;
  test::RandomCases random(1);
  for (int n = 0; n < 2000; ++n) {
    const Pose x = random.pose();
    const double x12 = x.x() - d * std::cos(x.z()), y12 = x.y() - d * std::sin(x.z());
    const double x34 = x.x() + d * std::cos(x.z()), y34 = x.y() + d * std::sin(x.z());
    const double s1 = std::sqrt(l * l - y12 * y12), s2 = std::sqrt(l * l - y34 * y34);
    const auto q = inverse_kinematics(g, x);
    ASSERT_TRUE(q) << x.transpose();
    EXPECT_NEAR((*q)(0), x12 - s1, 1e-12);
    EXPECT_NEAR((*q)(1), x12 + s1, 1e-12);
    EXPECT_NEAR((*q)(2), x34 - s2, 1e-12);
    EXPECT_NEAR((*q)(3), x34 + s2, 1e-12);
  }
}

TEST(InverseKinematics, RefusesWhatNoArmReaches) {
  const Geometry g;
  EXPECT_FALSE(inverse_kinematics(g, Pose(1.0, -0.9, 0.0)));       // below the arms
  EXPECT_FALSE(inverse_kinematics(g, Pose(1.0, -0.86, kPi / 2)));  // B12 only
  EXPECT_FALSE(inverse_kinematics(g, Pose(1.0, std::nan(""), 0.0)));
  EXPECT_FALSE(inverse_kinematics(g, Pose(1.0, -0.5, INFINITY)));
  EXPECT_TRUE(inverse_kinematics(g, Pose(1.0, -0.86, 0.0)));
}

TEST(InverseKinematics, EncoderOffsetsShiftTheReadings) {
  Geometry g;
  g.drive_offset = {0.001, -0.002, 0.003, -0.004};
  const Pose x(1.15, -0.55, 0.3);
  const DrivePositions q = *inverse_kinematics(g, x);
  const DrivePositions q0 = *inverse_kinematics(Geometry{}, x);
  for (int i = 0; i < kDrives; ++i) EXPECT_NEAR(q(i), q0(i) - g.drive_offset[i], 1e-15);
}

// forward ∘ inverse = identity, for every drive set, with full turns of θ. With all four
// drives `near` is up to 2.5 rad and a few centimetres away from the pose and must still
// pick its turn. Three drives have two assembly modes and `near` picks one (the pose's own
// below): there it is up to 0.05 rad and 5 mm away (whole turns: the next test). Near a
// singular subset (|k_j| < 0.25) the two modes come together and no seed tells them apart.
TEST(ForwardKinematics, InvertsTheInverseModel) {
  Geometry g;
  g.arm_length = {0.881, 0.879, 0.8805, 0.88};  // unequal arms, known to the model
  g.drive_offset = {0.001, 0.0, -0.002, 0.0005};
  Machine m;
  m.geometry = g;
  test::RandomCases random(2, m);
  for (int n = 0; n < 3000; ++n) {
    const Pose x = random.pose();
    const DrivePositions q = *inverse_kinematics(g, x);
    const Pose near = x + Pose(random.uniform(-0.03, 0.03), random.uniform(-0.03, 0.03),
                               random.uniform(-2.5, 2.5));
    const Pose near3 = x + Pose(random.uniform(-0.005, 0.005), random.uniform(-0.005, 0.005),
                                random.uniform(-0.05, 0.05));
    const DriveVector k = null_vector(*jacobian(g, x));
    for (DriveSet set : kSets) {
      if (set != DriveSet::all && std::abs(k(static_cast<int>(set) - 1)) < 0.25) continue;
      const auto back = forward_kinematics(g, q, set == DriveSet::all ? near : near3, set);
      ASSERT_TRUE(back) << "pose " << x.transpose() << " set " << static_cast<int>(set);
      EXPECT_NEAR(back->x(), x.x(), 1e-10);
      EXPECT_NEAR(back->y(), x.y(), 1e-10);
      EXPECT_NEAR(back->z(), x.z(), 1e-10);
    }
    const auto closed = forward_kinematics_closed_form(g, q, near.z());
    ASSERT_TRUE(closed);
    EXPECT_LT(pose_distance(g, *closed, x), 1e-10);
  }
}

TEST(ForwardKinematics, ThreeOfFourAgreeOnAPerfectRobot) {
  const Geometry g;
  test::RandomCases random(3);
  for (int n = 0; n < 2000; ++n) {
    const Pose x = random.pose();
    const DrivePositions q = *inverse_kinematics(g, x);
    const Pose all = *forward_kinematics(g, q, x, DriveSet::all);
    for (DriveSet set : kSets) {
      const auto three = forward_kinematics(g, q, x, set);
      ASSERT_TRUE(three);
      EXPECT_LT(pose_distance(g, *three, all), 1e-10) << static_cast<int>(set);
    }
  }
}

// Paper II.2.1: on a real robot the forward model depends on which three drives it trusts.
// The robot's arm i is 1 mm longer than the model says: the set without drive i is still
// exact, each other set is off by a fraction of a millimetre to a few millimetres, and so is
// the least-squares pose of all four.
//
// Three drives alone are singular where the cofactor k_j of the dropped drive j vanishes
// (the remaining arm lines up with the nacelle); near there a 1 mm error can leave them with
// no pose at all, or with two poses that straddle the truth. Such sets (|k_j| < 0.25) must
// either be refused or solve their three drives; the others must be solved.
TEST(ForwardKinematics, ThreeOfFourDifferOnARobotWithAnArmLengthError) {
  const Geometry model;
  test::RandomCases random(4);
  int solved = 0, refused = 0;
  for (int wrong = 0; wrong < kDrives; ++wrong) {
    Geometry robot;
    robot.arm_length[wrong] += 0.001;
    for (int n = 0; n < 500; ++n) {
      const Pose x = random.pose();
      const DrivePositions q = *inverse_kinematics(robot, x);
      const DriveVector k = null_vector(*jacobian(model, x));
      for (int skip = 0; skip < kDrives; ++skip) {
        const auto solution = forward_kinematics(model, q, x, static_cast<DriveSet>(skip + 1));
        const bool well_conditioned = std::abs(k(skip)) >= 0.25;
        if (!solution) {
          EXPECT_FALSE(well_conditioned) << "arm " << wrong + 1 << ", without drive " << skip + 1
                                         << " at " << x.transpose() << ", k = " << k.transpose();
          ++refused;
          continue;
        }
        ++solved;
        // It solves its three drives, in the model it has, to the 1e-9 m it promises.
        const DrivePositions qs = *inverse_kinematics(model, *solution);
        for (int i = 0; i < kDrives; ++i) {
          if (i != skip) {
            EXPECT_NEAR(qs(i), q(i), 1e-9);
          }
        }
        if (!well_conditioned) continue;
        const double error = pose_distance(model, *solution, x);
        if (skip == wrong) {
          EXPECT_LT(error, 1e-10) << "without the wrong arm the pose is exact";
        } else {
          EXPECT_GT(error, 1e-4) << "arm " << wrong + 1 << ", without drive " << skip + 1 << " at "
                                 << x.transpose();
          EXPECT_LT(error, 0.01);
        }
      }
      const Pose all = *forward_kinematics(model, q, x, DriveSet::all);
      const double all_error = pose_distance(model, all, x);
      EXPECT_GT(all_error, 1e-5);
      EXPECT_LT(all_error, 0.01);
    }
  }
  EXPECT_GT(refused, 0) << "no near-singular set: the test does not see that case";
  EXPECT_GT(solved, 7000);
}

// The reading of the drive a 3-of-4 model leaves out plays no part: 5–10 cm off, the other
// three still give the pose the inverse model was given, in its assembly mode, from seeds a
// several millimetres, up to 0.05 rad and whole turns away, on an imperfect robot the model knows.
// (Seeding from all four drives, as before, refused these or found the other mode.)
TEST(ForwardKinematics, ThreeOfFourIgnoreALargeErrorOnTheDriveTheyLeaveOut) {
  Geometry g;
  g.arm_length = {0.8812, 0.879, 0.8805, 0.88};
  g.drive_offset = {0.001, 0.0, -0.002, 0.0005};
  Machine m;
  m.geometry = g;
  test::RandomCases random(7, m);
  int checked = 0;
  for (int n = 0; n < 3000; ++n) {
    const Pose x = random.pose();
    const DriveVector k = null_vector(*jacobian(g, x));
    for (int skip = 0; skip < kDrives; ++skip) {
      if (std::abs(k(skip)) < 0.25) continue;  // nearly singular subset: see the test above
      DrivePositions q = *inverse_kinematics(g, x);
      q(skip) += (random.uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0) * random.uniform(0.05, 0.10);
      const Pose turned = x + Pose(0, 0, 2.0 * kPi * std::round(random.uniform(-2.4, 2.4)));
      const Pose near = turned + Pose(random.uniform(-0.005, 0.005), random.uniform(-0.005, 0.005),
                                      random.uniform(-0.05, 0.05));
      const auto back = forward_kinematics(g, q, near, static_cast<DriveSet>(skip + 1));
      ASSERT_TRUE(back) << "pose " << x.transpose() << " without drive " << skip + 1;
      ASSERT_LT(pose_distance(g, *back, turned), 1e-10)
          << "pose " << x.transpose() << " without drive " << skip + 1 << ": " << back->transpose();
      EXPECT_NEAR(back->z(), turned.z(), 1e-10);
      ++checked;
    }
  }
  EXPECT_GT(checked, 8000);
}

// The case: the nacelle at θ = 0.3 with drive 4 reading 8 cm short. Seeding from all
// four drives converged to the other assembly mode (θ ≈ 1.21) and returned it as valid.
TEST(ForwardKinematics, NearPicksTheAssemblyModeOfThreeDrives) {
  const Geometry g;
  const Pose x(1.15, -0.55, 0.3);
  DrivePositions q = *inverse_kinematics(g, x);
  const DriveVector k = null_vector(*jacobian(g, x));
  for (int skip = 0; skip < kDrives; ++skip) {
    if (std::abs(k(skip)) < 0.25) continue;
    for (double error : {-0.1, -0.08, -0.05, 0.05, 0.08, 0.1}) {
      DrivePositions bad = q;
      bad(skip) += error;
      const auto back = forward_kinematics(g, bad, Pose(1.16, -0.54, 0.3 + 0.2 + 4.0 * kPi),
                                           static_cast<DriveSet>(skip + 1));
      ASSERT_TRUE(back) << "without drive " << skip + 1 << ", error " << error;
      EXPECT_LT(pose_distance(g, *back, x + Pose(0, 0, 4.0 * kPi)), 1e-10)
          << "without drive " << skip + 1 << ", error " << error << ": " << back->transpose();
    }
  }
}

TEST(ForwardKinematics, RefusesDrivePositionsOfNoPose) {
  const Geometry g;
  const Pose near(1.15, -0.55, 0.0);
  EXPECT_FALSE(forward_kinematics(g, DrivePositions(1.0, 0.9, 0.4, 1.8), near));  // q2 < q1
  EXPECT_FALSE(forward_kinematics(g, DrivePositions(0.0, 1.9, 0.4, 1.8), near));  // 1.9 m apart
  EXPECT_FALSE(forward_kinematics(g, DrivePositions(0.4, 1.8, NAN, 1.8), near));
  EXPECT_FALSE(forward_kinematics(g, DrivePositions(0.4, 1.8, 0.4, 1.8), Pose(1.0, -0.5, NAN)));
  EXPECT_TRUE(forward_kinematics(g, DrivePositions(0.4, 1.8, 0.4, 1.8), near));
}

TEST(UnwrapAngle, MovesByWholeTurnsNextToNear) {
  EXPECT_NEAR(unwrap_angle(0.1, 4.0 * kPi), 4.0 * kPi + 0.1, 1e-12);
  EXPECT_NEAR(unwrap_angle(0.1 + 6.0 * kPi, -2.0 * kPi + 0.2), -2.0 * kPi + 0.1, 1e-12);
  EXPECT_NEAR(unwrap_angle(-3.0, 3.0), 2.0 * kPi - 3.0, 1e-12);
  for (double near = -20.0; near < 20.0; near += 0.37) {
    const double theta = unwrap_angle(1.234, near);
    EXPECT_LE(std::abs(theta - near), kPi + 1e-12);
    EXPECT_NEAR(std::remainder(theta - 1.234, 2.0 * kPi), 0.0, 1e-12);
  }
}

}  // namespace
}  // namespace archi
