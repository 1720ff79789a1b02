// Force distribution (paper III): every strategy produces the wrench; the two-arm strategy
// obeys the statics of two arms carrying the nacelle, rebuilt here from the drive forces
// alone; the Euclidean one is the least-norm solution.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>

#include "archi/distribution/force_distribution.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/model/kinematics.hpp"
#include "glpk_chebyshev.hpp"
#include "random_cases.hpp"

namespace archi {
namespace {

constexpr Strategy kAll[] = {Strategy::two_arm, Strategy::min_euclidean, Strategy::min_infinity};

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

TEST(ForceDistribution, EveryStrategyProducesTheWrench) {
  const Machine m;
  ForceDistribution distribution(m);
  test::RandomCases random(21);
  for (int n = 0; n < 10000; ++n) {
    const Pose x = random.pose();
    const Jacobian jm = *jacobian(m.geometry, x);
    const Wrench w = random.wrench();
    const double preload = random.uniform(-100.0, 100.0);
    for (Strategy s : kAll) {
      const DriveForces f = distribution.distribute(s, x, jm, w, preload).forces;
      EXPECT_LT((jm.transpose() * f - w).norm(), 1e-9 * w.norm())
          << strategy_name(s) << " at " << x.transpose() << ", wrench " << w.transpose();
    }
  }
}

// Each arm is a two-force member: it pushes the nacelle with g_i·e_i, e_i the unit vector
// from its drive's rail point P_i = (q_i, 0) to its joint, and the drive carries F_i = g_i·e_ix.
// From the drive forces alone: f1 = g1 e1 + g2 e2 at B12, f2 = g3 e3 + g4 e4 at B34, which
// must carry the wrench and meet (f1 − f2)·u = P.
TEST(ForceDistribution, TwoArmObeysTheStaticsOfTwoArms) {
  Geometry g;
  g.arm_length = {0.88, 0.881, 0.8795, 0.88};
  Machine m;
  m.geometry = g;
  test::RandomCases random(22, m);
  for (int n = 0; n < 10000; ++n) {
    const Pose x = random.pose();
    const Wrench w = random.wrench();
    const double preload = n % 4 == 0 ? 0.0 : random.uniform(-200.0, 200.0);
    const DriveForces fd = ForceDistribution::two_arm(g, x, w, preload);

    const ArmJoints b = arm_joints(g, x);
    const DrivePositions q = *inverse_kinematics(g, x);
    Eigen::Vector2d f[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
    for (int i = 0; i < kDrives; ++i) {
      const Eigen::Vector2d& joint = i < 2 ? b.b12 : b.b34;
      const Eigen::Vector2d e = (joint - Eigen::Vector2d(q(i), 0.0)).normalized();
      EXPECT_NEAR((joint - Eigen::Vector2d(q(i), 0.0)).norm(), g.arm_length[i], 1e-12);
      f[i / 2] += fd(i) / e.x() * e;
    }
    const Eigen::Vector2d u(std::cos(x.z()), std::sin(x.z()));
    const Eigen::Vector2d c = x.head<2>();
    const double scale = 1e-9 * (w.norm() + std::abs(preload));
    EXPECT_NEAR((f[0] - f[1]).dot(u), preload, scale) << "at " << x.transpose();
    EXPECT_NEAR((f[0] + f[1]).x(), w.x(), scale);
    EXPECT_NEAR((f[0] + f[1]).y(), w.y(), scale);
    EXPECT_NEAR(cross(b.b12 - c, f[0]) + cross(b.b34 - c, f[1]), w.z(), scale);
  }
}

// A preload changes only the internal force: its drive forces are in the kernel of J_mᵀ.
TEST(ForceDistribution, TwoArmPreloadIsAnInternalForce) {
  const Geometry g;
  test::RandomCases random(23);
  for (int n = 0; n < 1000; ++n) {
    const Pose x = random.pose();
    const Jacobian jm = *jacobian(g, x);
    const DriveForces internal = ForceDistribution::two_arm(g, x, Wrench::Zero(), 100.0);
    EXPECT_GT(internal.norm(), 10.0);
    EXPECT_LT((jm.transpose() * internal).norm(), 1e-9 * internal.norm());
    EXPECT_NEAR(std::abs(internal.normalized().dot(null_vector(jm))), 1.0, 1e-12);
  }
}

// Paper eq. 10: F̄ = J_mᵀ⁺ F_nac lies in the range of J_m, orthogonal to the kernel, and is
// the least-norm solution (here from Eigen's complete orthogonal decomposition).
TEST(ForceDistribution, MinEuclideanIsTheLeastNormSolution) {
  test::RandomCases random(24);
  for (int n = 0; n < 10000; ++n) {
    const Jacobian jm = *jacobian(Geometry{}, random.pose());
    const Wrench w = random.wrench();
    const DriveForces fbar = ForceDistribution::min_euclidean(jm, w);
    const DriveVector k = null_vector(jm);
    EXPECT_LT(std::abs(fbar.dot(k)), 1e-12 * fbar.norm());
    const Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, kDof, kDrives>> cod(
        jm.transpose());
    const DriveForces least_norm = cod.solve(w);
    EXPECT_LT((fbar - least_norm).norm(), 1e-9 * fbar.norm());
    // No other λ does better: ‖F̄ + λk‖² = ‖F̄‖² + λ² for any λ, which a step shows.
    for (double lambda : {-10.0, -1e-3, 1e-3, 10.0})
      EXPECT_GT((fbar + lambda * k).norm(), fbar.norm());
  }
}

TEST(ForceDistribution, ReportsTheInternalForceAndThePeak) {
  const Machine m;
  ForceDistribution distribution(m);
  test::RandomCases random(25);
  for (int n = 0; n < 2000; ++n) {
    const Pose x = random.pose();
    const Jacobian jm = *jacobian(m.geometry, x);
    const Wrench w = random.wrench();
    const DriveForces fbar = ForceDistribution::min_euclidean(jm, w);
    const DriveVector k = null_vector(jm);
    for (Strategy s : kAll) {
      const Distribution d = distribution.distribute(s, x, jm, w, 50.0);
      EXPECT_LT((fbar + d.internal * k - d.forces).norm(), 1e-9 * (1.0 + d.forces.norm()));
      EXPECT_DOUBLE_EQ(d.peak, d.forces.cwiseAbs().maxCoeff());
      EXPECT_EQ(d.exceeds_limit, d.peak > m.limits.drive_force);
    }
    EXPECT_NEAR(distribution.distribute(Strategy::min_euclidean, x, jm, w).internal, 0.0,
                1e-9 * fbar.norm());
  }
}

// wrench_infeasible exactly when even the linear program's optimum is above the limit; and
// then the forces are within the continuity slack of the optimum (the limit is lost anyway,
// the controller scales them down; continuity is kept, docs/model.md "Continuity").
TEST(ForceDistribution, SaysWhenNoStrategyCanProduceTheWrench) {
  Machine m;
  m.limits.drive_force = 300.0;
  ForceDistribution distribution(m, 5.0);
  test::GlpkChebyshev lp;
  test::RandomCases random(26);
  int infeasible = 0, feasible = 0;
  for (int n = 0; n < 5000; ++n) {
    const Pose x = random.pose();
    const Jacobian jm = *jacobian(m.geometry, x);
    const Wrench w = random.wrench(400.0, 20.0);
    const auto best = lp.solve(jm, w);
    ASSERT_TRUE(best);
    if (std::abs(best->peak - m.limits.drive_force) < 1e-6) continue;  // undecidable in doubles
    const bool over = best->peak > m.limits.drive_force;
    (over ? infeasible : feasible)++;
    for (Strategy s : kAll) {
      const Distribution d = distribution.distribute(s, x, jm, w, 0.0);
      EXPECT_EQ(d.wrench_infeasible, over) << strategy_name(s) << ": optimum " << best->peak;
      if (s == Strategy::min_infinity) {
        // The slack may trade newtons for continuity, but never cross the limit for it.
        if (over) {
          EXPECT_GE(d.peak, best->peak * (1.0 - 1e-9));
          EXPECT_LE(d.peak, best->peak * (1.0 + 1e-9) + 5.0);
        } else {
          EXPECT_LE(d.peak, m.limits.drive_force * (1.0 + 1e-9));
        }
      }
    }
  }
  EXPECT_GT(infeasible, 100);
  EXPECT_GT(feasible, 100);
}

TEST(Strategy, NamesRoundTrip) {
  for (Strategy s : kAll) EXPECT_EQ(parse_strategy(strategy_name(s)), s);
  EXPECT_EQ(strategy_name(Strategy::two_arm), "two-arm");
  EXPECT_EQ(strategy_name(Strategy::min_euclidean), "euclidean");
  EXPECT_EQ(strategy_name(Strategy::min_infinity), "infinity");
  EXPECT_FALSE(parse_strategy("Infinity"));
  EXPECT_FALSE(parse_strategy(""));
  EXPECT_FALSE(parse_strategy("two_arm"));
}

}  // namespace
}  // namespace archi
