// Velocity model (paper eq. 1, 2): J_m and its time derivative against finite differences,
// the null vector of J_mᵀ against its definition and an SVD, ẋ = J_m⁺ q̇ against Eigen's
// pseudo-inverse.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>

#include "archi/model/jacobian.hpp"
#include "archi/model/kinematics.hpp"
#include "random_cases.hpp"

namespace archi {
namespace {

// ∂q/∂x by central differences of the inverse model.
Jacobian finite_difference_jacobian(const Geometry& g, const Pose& x) {
  constexpr double h = 1e-6;
  Jacobian fd;
  for (int c = 0; c < kDof; ++c) {
    const Pose dx = h * Pose::Unit(c);
    fd.col(c) = (*inverse_kinematics(g, x + dx) - *inverse_kinematics(g, x - dx)) / (2.0 * h);
  }
  return fd;
}

TEST(Jacobian, MatchesFiniteDifferencesOfTheInverseModel) {
  Geometry g;
  g.arm_length = {0.88, 0.881, 0.879, 0.88};
  Machine m;
  m.geometry = g;
  test::RandomCases random(11, m);
  for (int n = 0; n < 5000; ++n) {
    const Pose x = random.pose();
    const auto jm = jacobian(g, x);
    ASSERT_TRUE(jm);
    // Central differences: truncation ~h² and rounding ~1e-10, against entries of order 1.
    EXPECT_LT((*jm - finite_difference_jacobian(g, x)).cwiseAbs().maxCoeff(), 1e-8)
        << "at " << x.transpose();
  }
}

// Equal arms: the matrix printed in the paper (eq. 1), entry by entry.
TEST(Jacobian, IsThePapersMatrixOnEqualArms) {
  const Geometry g;
  const double l = g.arm_length[0], d = g.half_width;
  test::RandomCases random(12);
  for (int n = 0; n < 2000; ++n) {
    const Pose x = random.pose();
    const double c = std::cos(x.z()), s = std::sin(x.z());
    const double y12 = x.y() - d * s, y34 = x.y() + d * s;
    const double r1 = y12 / std::sqrt(l * l - y12 * y12), r2 = y34 / std::sqrt(l * l - y34 * y34);
    Jacobian paper;
    paper << 1, r1, d * (s - r1 * c),  //
        1, -r1, d * (s + r1 * c),      //
        1, r2, d * (-s + r2 * c),      //
        1, -r2, d * (-s - r2 * c);
    EXPECT_LT((*jacobian(g, x) - paper).cwiseAbs().maxCoeff(), 1e-13);
  }
}

TEST(Jacobian, RefusesWhatNoArmReaches) {
  const Geometry g;
  EXPECT_FALSE(jacobian(g, Pose(1.0, -0.9, 0.0)));
  EXPECT_FALSE(jacobian(g, Pose(1.0, NAN, 0.0)));
  EXPECT_FALSE(jacobian_derivative(g, Pose(1.0, -0.9, 0.0), PoseRate(1, 0, 0)));
  EXPECT_FALSE(jacobian_derivative(g, Pose(1.0, -0.5, 0.0), PoseRate(NAN, 0, 0)));
}

// dJ_m/dt along ẋ = (J_m(x + hẋ) − J_m(x − hẋ)) / 2h.
TEST(JacobianDerivative, MatchesFiniteDifferencesOfTheJacobianAlongTheRate) {
  Geometry g;
  g.arm_length = {0.879, 0.88, 0.88, 0.881};
  Machine m;
  m.geometry = g;
  test::RandomCases random(13, m);
  constexpr double h = 1e-7;
  for (int n = 0; n < 3000; ++n) {
    const Pose x = random.pose();
    const PoseRate xd = random.pose_rate();
    const auto jd = jacobian_derivative(g, x, xd);
    ASSERT_TRUE(jd);
    const Jacobian fd = (*jacobian(g, x + h * xd) - *jacobian(g, x - h * xd)) / (2.0 * h);
    // Entries reach ~10 (θ̇ up to 12.6 rad/s); truncation ~h²·|ẋ|³, rounding ~1e-9.
    EXPECT_LT((*jd - fd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + jd->cwiseAbs().maxCoeff()))
        << "at " << x.transpose() << " rate " << xd.transpose();
  }
}

TEST(NullVector, SpansTheKernelOfTheTransposedJacobian) {
  test::RandomCases random(14);
  for (int n = 0; n < 5000; ++n) {
    const Jacobian jm = *jacobian(Geometry{}, random.pose());
    const DriveVector k = null_vector(jm);
    EXPECT_LT((jm.transpose() * k).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(k.norm(), 1.0, 1e-14);
    EXPECT_NEAR(k.sum(), 0.0, 1e-14);
    // The kernel from an SVD: the last right singular vector of J_mᵀ.
    const Eigen::JacobiSVD<Eigen::Matrix<double, kDof, kDrives>> svd(jm.transpose(),
                                                                     Eigen::ComputeFullV);
    EXPECT_NEAR(std::abs(k.dot(svd.matrixV().col(kDrives - 1))), 1.0, 1e-12);
  }
}

// Along a path through the workspace with four full turns, k changes smoothly: every step
// is small and none flips its sign.
TEST(NullVector, IsContinuousAlongAPath) {
  const Geometry g;
  constexpr int kSteps = 20000;
  DriveVector previous = null_vector(*jacobian(g, Pose(0.95, -0.5, kPi / 2)));
  for (int n = 1; n <= kSteps; ++n) {
    const double s = static_cast<double>(n) / kSteps;
    const Pose x(0.95 + 0.4 * s + 0.1 * std::sin(6.0 * kPi * s), -0.5 - 0.15 * s,
                 kPi / 2 - 8.0 * kPi * s);
    const DriveVector k = null_vector(*jacobian(g, x));
    EXPECT_LT((k - previous).norm(), 0.01) << "step " << n << " at " << x.transpose();
    previous = k;
  }
}

// Full turns change nothing: k is a function of the pose, not of the path to it.
TEST(NullVector, IsTheSameAfterAFullTurn) {
  const Geometry g;
  test::RandomCases random(15);
  for (int n = 0; n < 500; ++n) {
    const Pose x = random.pose();
    const DriveVector k = null_vector(*jacobian(g, x));
    const DriveVector k_turned = null_vector(*jacobian(g, x + Pose(0, 0, 2.0 * kPi)));
    EXPECT_LT((k - k_turned).norm(), 1e-12);
  }
}

TEST(PoseRate, IsThePseudoInverseOfTheJacobian) {
  test::RandomCases random(16);
  for (int n = 0; n < 3000; ++n) {
    const Jacobian jm = *jacobian(Geometry{}, random.pose());
    const PoseRate xd = random.pose_rate();
    // Consistent drive rates give the pose rate back exactly ...
    EXPECT_LT((pose_rate(jm, jm * xd) - xd).cwiseAbs().maxCoeff(), 1e-10);
    // ... and inconsistent ones (encoder noise, an imperfect robot) its least-squares value.
    const DriveVelocities qd = jm * xd + 0.01 * DriveVelocities::Random();
    const Eigen::Matrix<double, kDof, kDrives> pinv =
        Eigen::CompleteOrthogonalDecomposition<Jacobian>(jm).pseudoInverse();
    EXPECT_LT((pose_rate(jm, qd) - pinv * qd).cwiseAbs().maxCoeff(), 1e-10);
  }
}

}  // namespace
}  // namespace archi
