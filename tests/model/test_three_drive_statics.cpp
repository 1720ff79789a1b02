// Statics on three drives (model/three_drive_statics.hpp) against the four-drive statics with
// the internal force λ chosen so that the failed drive's force is zero, the conditioning against
// the determinants of the three-drive matrices, and the pose rate against the motion it came from.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "archi/distribution/force_distribution.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/model/three_drive_statics.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "random_cases.hpp"

namespace archi {
namespace {

Eigen::Matrix3d without_row(const Jacobian& jm, int failed) {
  Eigen::Matrix3d j3;
  for (int r = 0, row = 0; r < kDrives; ++r)
    if (r != failed) j3.row(row++) = jm.row(r);
  return j3;
}

TEST(ThreeDriveStatics, AreTheFourDriveStaticsWithTheFailedDrivesForceAtZero) {
  const Machine m;
  test::RandomCases random(31);
  int checked = 0;
  for (int n = 0; n < 4000; ++n) {
    const Pose x = random.pose();
    const Jacobian jm = *jacobian(m.geometry, x);
    const Wrench w = random.wrench();
    // Friction as the carriages would have it: a few newtons each, either way.
    DriveForces fr;
    for (int i = 0; i < kDrives; ++i) fr(i) = random.uniform(-10.0, 10.0);
    for (int failed = 0; failed < kDrives; ++failed) {
      const DriveVector k = null_vector(jm);
      if (std::abs(k(failed)) < 0.05) continue;  // the reference divides by k_f
      // Reference: G = F − friction solves J_mᵀ G = w on the line Ḡ + λk; the failed drive's
      // force is zero where G_f = −friction_f.
      const DriveForces gbar = ForceDistribution::min_euclidean(jm, w);
      const double lambda = (-fr(failed) - gbar(failed)) / k(failed);
      const DriveForces reference = gbar + lambda * k + fr;
      const auto forces = three_drive_forces(jm, failed, w, fr);
      ASSERT_TRUE(forces.has_value()) << x.transpose();
      EXPECT_EQ((*forces)(failed), 0.0);
      EXPECT_LT((*forces - reference).norm(), 1e-9 * (1.0 + reference.norm()))
          << "drive " << failed + 1 << " failed at " << x.transpose();
      // What reaches the nacelle: the three forces less every carriage's friction.
      DriveForces real = *forces - fr;
      EXPECT_LT((jm.transpose() * real - w).norm(), 1e-9 * (1.0 + w.norm()));
      ++checked;
    }
  }
  EXPECT_GT(checked, 10000);
}

TEST(ThreeDriveStatics, ConditioningIsTheShareOfTheThreeDrivesDeterminantAndBoundsTheForces) {
  const Machine m;
  test::RandomCases random(32);
  for (int n = 0; n < 4000; ++n) {
    const Pose x = random.pose();
    const Jacobian jm = *jacobian(m.geometry, x);
    double dets[kDrives], sum = 0.0;
    for (int i = 0; i < kDrives; ++i) {
      dets[i] = without_row(jm, i).determinant();
      sum += dets[i] * dets[i];
    }
    const Wrench w = random.wrench();
    const double euclidean = ForceDistribution::min_euclidean(jm, w).norm();
    for (int failed = 0; failed < kDrives; ++failed) {
      const double c = three_drive_conditioning(jm, failed);
      EXPECT_NEAR(c, std::abs(dets[failed]) / std::sqrt(sum), 1e-12);
      EXPECT_LE(c, 1.0);
      if (c < 1e-6) continue;
      // The loss of drive f multiplies the drive forces by at most 1/|k_f| (no friction).
      const DriveForces f = *three_drive_forces(jm, failed, w, DriveForces::Zero());
      EXPECT_LE(f.norm(), euclidean / c * (1.0 + 1e-9) + 1e-9);
    }
  }
}

TEST(ThreeDriveStatics, PoseRateComesFromTheThreeDrivesAlone) {
  const Machine m;
  test::RandomCases random(33);
  for (int n = 0; n < 2000; ++n) {
    const Pose x = random.pose();
    const Jacobian jm = *jacobian(m.geometry, x);
    const PoseRate xd = random.pose_rate();
    for (int failed = 0; failed < kDrives; ++failed) {
      if (three_drive_conditioning(jm, failed) < 0.05) continue;
      DriveVelocities qd = jm * xd;
      qd(failed) = 1e3;  // a lost encoder's reading plays no part
      const auto rate = three_drive_pose_rate(jm, failed, qd);
      ASSERT_TRUE(rate.has_value());
      EXPECT_LT((*rate - xd).norm(), 1e-9 * (1.0 + xd.norm()));
    }
  }
}

// The paper's move turns θ from 90° to 0°: near 45° the arm of drive 1 points at the joint the
// three others fix, and without drive 1 the robot is singular.
TEST(ThreeDriveStatics, WithoutDrive1ThePapersMoveMeetsASingularityNear45Degrees) {
  const Machine m;
  auto k1 = [&](double s) {
    const Pose x = kPaperMoveStart + s * (kPaperMoveEnd - kPaperMoveStart);
    return null_vector(*jacobian(m.geometry, x))(0);
  };
  double lo = 0.0, hi = 1.0;  // k_1 > 0 at the start, < 0 at the end
  ASSERT_GT(k1(lo), 0.0);
  ASSERT_LT(k1(hi), 0.0);
  for (int i = 0; i < 60; ++i) ((k1(0.5 * (lo + hi)) > 0.0) ? lo : hi) = 0.5 * (lo + hi);
  const Pose singular = kPaperMoveStart + lo * (kPaperMoveEnd - kPaperMoveStart);
  EXPECT_NEAR(degrees(singular.z()), 45.0, 10.0);
  const Jacobian jm = *jacobian(m.geometry, singular);
  EXPECT_LT(std::abs(without_row(jm, 0).determinant()), 1e-12);
  EXPECT_LT(three_drive_conditioning(jm, 0), 1e-9);
  EXPECT_FALSE(three_drive_forces(jm, 0, Wrench(10.0, 0.0, 0.0), DriveForces::Zero()));
  // Without drive 2 or 4 the robot is well conditioned there (drive 3 meets its own
  // singularity a little further on).
  EXPECT_GT(three_drive_conditioning(jm, 1), 0.5);
  EXPECT_GT(three_drive_conditioning(jm, 3), 0.5);
}

}  // namespace
}  // namespace archi
