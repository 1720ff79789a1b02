// The minimum infinity norm over a null space of 1 to 3 dimensions (M = 4, 5, 6 drives for 3
// degrees of freedom) against two references that share nothing with its simplex: GLPK's LP
// of the same problem, which does not use the null space, and a brute-force enumeration of
// every vertex of the Chebyshev problem. Then the continuity rule and the rate bound in R
// dimensions, and ARCHI's own case against ForceDistribution.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include <Eigen/QR>

#include "archi/distribution/null_space_distribution.hpp"
#include "archi/model/jacobian.hpp"
#include "glpk_chebyshev_n.hpp"
#include "random_cases.hpp"

namespace archi {
namespace {

constexpr int kDofs = 3;

template <int M>
using Dist = NullSpaceDistribution<M, kDofs>;

// A random J_m (M × 3) of a planar machine: rows (1, a, b) scaled per drive, like ARCHI's
// (a drive moves along one axis; its row says how the pose moves it), with a ∈ [−3, 3],
// b ∈ [−0.2, 0.2] m, and a wrench up to 300 N, 200 N·m.
template <int M>
struct Case {
  typename Dist<M>::JacobianM jm;
  typename Dist<M>::WrenchM wrench;
};
template <int M>
Case<M> random_case(test::RandomCases& random) {
  Case<M> c;
  for (int i = 0; i < M; ++i) {
    const double sign = random.uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0;
    c.jm.row(i) << sign, random.uniform(-3.0, 3.0), random.uniform(-0.2, 0.2);
  }
  c.wrench = random.wrench();
  return c;
}

// Every vertex of min t s.t. |f_i + n_i λ| ≤ t: R + 1 rows, signs s_i, s_i (f_i + n_i λ) = t;
// the least true norm among them. The optimum of a bounded LP is one of its vertices.
template <int M, int R>
double brute_force(const Eigen::Matrix<double, M, 1>& f, const Eigen::Matrix<double, M, R>& n) {
  double best = std::numeric_limits<double>::infinity();
  int rows[R + 1];
  for (int i = 0; i <= R; ++i) rows[i] = i;
  for (;;) {
    for (int signs = 0; signs < (1 << (R + 1)); ++signs) {
      Eigen::Matrix<double, R + 1, R + 1> a;
      Eigen::Matrix<double, R + 1, 1> b;
      for (int r = 0; r <= R; ++r) {
        const double s = (signs >> r) & 1 ? 1.0 : -1.0;
        a.row(r).template head<R>() = s * n.row(rows[r]);
        a(r, R) = -1.0;
        b(r) = -s * f(rows[r]);
      }
      const Eigen::FullPivLU<Eigen::Matrix<double, R + 1, R + 1>> lu(a);
      if (!lu.isInvertible()) continue;
      const Eigen::Matrix<double, R + 1, 1> x = lu.solve(b);
      best = std::min(best, (f + n * x.template head<R>()).cwiseAbs().maxCoeff());
    }
    int k = R;  // next combination of R + 1 rows out of M
    while (k >= 0 && rows[k] == M - R - 1 + k) --k;
    if (k < 0) break;
    ++rows[k];
    for (int j = k + 1; j <= R; ++j) rows[j] = rows[j - 1] + 1;
  }
  return best;
}

template <int M>
void agrees_with_glpk_and_brute_force(std::uint64_t seed) {
  constexpr int R = M - kDofs;
  test::GlpkChebyshevN lp(M, kDofs);
  test::RandomCases random(seed);
  double worst_lp = 0.0, worst_brute = 0.0;
  int brute_cases = 0;
  for (int c = 0; c < 10000; ++c) {
    const Case<M> k = random_case<M>(random);
    typename Dist<M>::NullBasis n;
    ASSERT_TRUE(Dist<M>::null_basis(k.jm, &n));
    ASSERT_LT((k.jm.transpose() * n).cwiseAbs().maxCoeff(), 1e-12);
    const auto fbar = Dist<M>::min_euclidean(k.jm, k.wrench);
    const ChebyshevSolution<R> ours = min_infinity_norm<M, R>(fbar, n);
    ASSERT_TRUE(ours.ok) << "case " << c;
    const auto forces = fbar + n * ours.lambda;
    ASSERT_LT((k.jm.transpose() * forces - k.wrench).norm(), 1e-9 * (1.0 + k.wrench.norm()));
    const auto reference = lp.solve(k.jm, k.wrench);
    ASSERT_TRUE(reference) << "GLPK found no optimum, case " << c;
    const double tol = 1e-9 * reference->peak;
    EXPECT_NEAR(ours.value, reference->peak, tol) << "R = " << R << ", case " << c;
    worst_lp = std::max(worst_lp, std::abs(ours.value - reference->peak) / reference->peak);
    if (c % 10 == 0) {  // the enumeration costs C(M, R + 1)·2^(R + 1) solves
      const double brute = brute_force<M, R>(fbar, n);
      EXPECT_NEAR(ours.value, brute, 1e-9 * brute) << "R = " << R << ", case " << c;
      worst_brute = std::max(worst_brute, std::abs(ours.value - brute) / brute);
      ++brute_cases;
    }
  }
  std::ostringstream worst;
  worst << std::scientific << worst_lp << " (GLPK, 10000 cases), " << worst_brute
        << " (vertex enumeration, " << brute_cases << " cases)";
  ::testing::Test::RecordProperty("worst_relative_difference", worst.str());
}

TEST(NullSpaceDistribution, OneDimensionEqualsGlpkAndTheVertexEnumeration) {
  agrees_with_glpk_and_brute_force<4>(41);
}
TEST(NullSpaceDistribution, TwoDimensionsEqualGlpkAndTheVertexEnumeration) {
  agrees_with_glpk_and_brute_force<5>(42);
}
TEST(NullSpaceDistribution, ThreeDimensionsEqualGlpkAndTheVertexEnumeration) {
  agrees_with_glpk_and_brute_force<6>(43);
}

// Degenerate problems: where many references tie (integer-valued J_m and wrenches, drives
// with identical rows, F_nac = 0 so that F̄ = 0) the best reference's vertex may fail the
// check, and the simplex that goes on from it must not cycle or stop short. Some cases must
// take that path, or this test does not see it.
template <int M>
void degenerate_problems_reach_the_optimum(std::uint64_t seed) {
  constexpr int R = M - kDofs;
  test::GlpkChebyshevN lp(M, kDofs);
  std::mt19937_64 engine(seed);
  std::uniform_int_distribution<int> small(-2, 2);
  int solved = 0, walked = 0;
  for (int c = 0; c < 3000; ++c) {
    typename Dist<M>::JacobianM jm;
    for (int i = 0; i < M; ++i)
      jm.row(i) << (small(engine) >= 0 ? 1.0 : -1.0), small(engine), small(engine);
    if (c % 3 == 0) jm.row(M - 1) = jm.row(M - 2);  // two drives alike
    typename Dist<M>::WrenchM w(10.0 * small(engine), 10.0 * small(engine), 10.0 * small(engine));
    if (c % 7 == 0) w.setZero();
    typename Dist<M>::NullBasis n;
    if (!Dist<M>::null_basis(jm, &n)) continue;
    const auto fbar = Dist<M>::min_euclidean(jm, w);
    const ChebyshevSolution<R> ours = min_infinity_norm<M, R>(fbar, n);
    ASSERT_TRUE(ours.ok) << jm;
    const auto reference = lp.solve(jm, w);
    ASSERT_TRUE(reference);
    EXPECT_NEAR(ours.value, reference->peak, 1e-9 * (1.0 + reference->peak)) << jm << "\n"
                                                                             << w.transpose();
    EXPECT_NEAR(ours.value, (brute_force<M, R>(fbar, n)), 1e-9 * (1.0 + reference->peak));
    if (w.isZero()) {
      EXPECT_LT(ours.value, 1e-12);
    }
    ++solved;
    if (ours.pivots > 0) ++walked;
  }
  EXPECT_GT(solved, 1000);
  EXPECT_GT(walked, 10) << "R = " << R << ": no case needed the simplex after the best reference";
  ::testing::Test::RecordProperty("walked_R" + std::to_string(R), walked);
}

TEST(NullSpaceDistribution, DegenerateProblemsInTwoDimensionsStillReachTheOptimum) {
  degenerate_problems_reach_the_optimum<5>(50);
}
TEST(NullSpaceDistribution, DegenerateProblemsStillReachTheOptimum) {
  degenerate_problems_reach_the_optimum<6>(44);
}

// Nearly parallel rows of J_m (two drives almost alike: references holding both are nearly
// of rank below R, their minors tiny) and exactly mirrored ones (a drive and its opposite),
// against the vertex enumeration and GLPK.
template <int M>
void nearly_parallel_rows_reach_the_optimum(std::uint64_t seed) {
  constexpr int R = M - kDofs;
  test::GlpkChebyshevN lp(M, kDofs);
  test::RandomCases random(seed);
  const double offsets[] = {0.0, 1e-12, 1e-9, 1e-6, 1e-3};
  int compared = 0;
  for (int c = 0; c < 2000; ++c) {
    Case<M> k = random_case<M>(random);
    const double offset = offsets[c % 5];
    k.jm.row(1) = k.jm.row(0) + offset * Eigen::RowVector3d(random.uniform(-1.0, 1.0),
                                                            random.uniform(-1.0, 1.0),
                                                            random.uniform(-1.0, 1.0));
    if (c % 2 == 0) k.jm.row(3) = -k.jm.row(2);
    typename Dist<M>::NullBasis n;
    ASSERT_TRUE(Dist<M>::null_basis(k.jm, &n)) << k.jm;
    const auto fbar = Dist<M>::min_euclidean(k.jm, k.wrench);
    const ChebyshevSolution<R> ours = min_infinity_norm<M, R>(fbar, n);
    ASSERT_TRUE(ours.ok) << k.jm;
    const double brute = brute_force<M, R>(fbar, n);
    EXPECT_NEAR(ours.value, brute, 1e-9 * brute)
        << "R = " << R << ", offset " << offset << ", case " << c;
    // GLPK too where J_m is well conditioned: where the optimum is above 10 kN for a wrench of
    // 300 N, its own tolerances (1e-10 on J_mᵀ F = F_nac) reach 1e-9 of the peak.
    if (brute > 1e4) continue;
    const auto reference = lp.solve(k.jm, k.wrench);
    ASSERT_TRUE(reference);
    EXPECT_NEAR(ours.value, reference->peak, 1e-9 * reference->peak)
        << "R = " << R << ", offset " << offset << ", case " << c;
    ++compared;
  }
  EXPECT_GT(compared, 1900);
}

TEST(NullSpaceDistribution, NearlyParallelRowsInTwoDimensions) {
  nearly_parallel_rows_reach_the_optimum<5>(51);
}
TEST(NullSpaceDistribution, NearlyParallelRowsInThreeDimensions) {
  nearly_parallel_rows_reach_the_optimum<6>(52);
}

// The optimum does not depend on the basis of the null space: the same peak in a rotated one.
TEST(NullSpaceDistribution, TheOptimumDoesNotDependOnTheBasis) {
  test::RandomCases random(45);
  for (int c = 0; c < 1000; ++c) {
    const Case<6> k = random_case<6>(random);
    Dist<6>::NullBasis n;
    ASSERT_TRUE(Dist<6>::null_basis(k.jm, &n));
    const Eigen::Matrix3d q = Eigen::Matrix3d::Random().householderQr().householderQ();
    const auto fbar = Dist<6>::min_euclidean(k.jm, k.wrench);
    const Eigen::Matrix<double, 6, 3> turned = n * q;
    EXPECT_NEAR((min_infinity_norm<6, 3>(fbar, n).value),
                (min_infinity_norm<6, 3>(fbar, turned).value),
                1e-9 * (1.0 + fbar.cwiseAbs().maxCoeff()));
  }
}

// ARCHI's own case through the general code: the same peak as ForceDistribution's 12
// candidates, for the same J_m and wrench.
TEST(NullSpaceDistribution, ArchisCaseEqualsForceDistribution) {
  const Machine m;
  test::RandomCases random(46);
  Dist<4> general(m.limits.drive_force, 0.0, 0.0);
  ForceDistribution archi(m, 0.0, 0.0);
  for (int c = 0; c < 3000; ++c) {
    const Pose x = random.pose();
    const Jacobian jm = *jacobian(m.geometry, x);
    const Wrench w = random.wrench();
    const double expected = archi.distribute(Strategy::min_infinity, x, jm, w).peak;
    EXPECT_NEAR(general.distribute(Strategy::min_infinity, jm, w).peak, expected, 1e-9 * expected);
  }
}

// distribute() in R = 2 and 3 along slowly moving problems with a limit that is often reached:
// within the limit wherever the optimum is; the null-space force moves at most the rate bound
// per call unless the limit forced it (a drive is then at the limit); without a rate bound,
// within the slack of the optimum; J_mᵀ F = F_nac always.
template <int M>
void keeps_the_limit_and_the_rate(std::uint64_t seed) {
  constexpr int R = M - kDofs;
  const double limit = 150.0, slack = 0.5, rate = 2.0;
  test::RandomCases random(seed);
  for (const double bound : {0.0, rate}) {
    Dist<M> dist(limit, slack, bound);
    int held = 0, forced = 0;
    Case<M> k = random_case<M>(random);
    Case<M> goal = random_case<M>(random);
    typename Dist<M>::Forces previous = Dist<M>::Forces::Zero();
    for (int c = 0; c < 6000; ++c) {
      if (c % 200 == 0) goal = random_case<M>(random);
      k.jm += 0.02 * (goal.jm - k.jm);
      k.wrench += 0.05 * (goal.wrench - k.wrench) + random.wrench(5.0, 2.0);
      typename Dist<M>::NullBasis n;
      ASSERT_TRUE(Dist<M>::null_basis(k.jm, &n));
      const auto fbar = Dist<M>::min_euclidean(k.jm, k.wrench);
      const double best = min_infinity_norm<M, R>(fbar, n).value;
      const DistributionOf<M> d = dist.distribute(Strategy::min_infinity, k.jm, k.wrench);
      ASSERT_FALSE(d.singular);
      ASSERT_LT((k.jm.transpose() * d.forces - k.wrench).norm(), 1e-9 * (1.0 + k.wrench.norm()));
      const double tol = 1e-9 * (1.0 + best);
      const double hard = best <= limit ? limit : best + slack;
      EXPECT_GE(d.peak, best - tol);
      EXPECT_LE(d.peak, hard + tol) << "R = " << R << ", call " << c;
      if (bound == 0.0) {
        EXPECT_LE(d.peak, std::min(best + slack, hard) + tol);
      }
      if (bound > 0.0 && c > 0) {
        // The previous null-space force read in this call's basis, as distribute() does.
        const auto near = n * (n.transpose() * previous);
        const double moved = (d.internal - near).norm();
        if (moved > rate + 1e-9) {
          ++forced;
          EXPECT_NEAR(d.peak, hard, 1e-6) << "R = " << R << ", moved " << moved << " at call " << c;
        } else if (d.peak > best + slack + 1e-6) {
          ++held;
        }
      }
      previous = d.internal;
    }
    if (bound > 0.0) {
      EXPECT_GT(held, 50) << "R = " << R
                          << ": the rate bound never held λ: this test cannot see it";
      ::testing::Test::RecordProperty("forced_by_the_limit_R" + std::to_string(R), forced);
    }
  }
}

TEST(NullSpaceDistribution, TwoDimensionsKeepTheLimitAndTheRate) {
  keeps_the_limit_and_the_rate<5>(47);
}
TEST(NullSpaceDistribution, ThreeDimensionsKeepTheLimitAndTheRate) {
  keeps_the_limit_and_the_rate<6>(48);
}

// The continuity rule in R dimensions: a λ within the slack stays where it is.
TEST(NullSpaceDistribution, AnAdmissibleLambdaDoesNotMove) {
  test::RandomCases random(49);
  for (int c = 0; c < 2000; ++c) {
    const Case<6> k = random_case<6>(random);
    Dist<6>::NullBasis n;
    ASSERT_TRUE(Dist<6>::null_basis(k.jm, &n));
    const auto fbar = Dist<6>::min_euclidean(k.jm, k.wrench);
    const ChebyshevSolution<3> best = min_infinity_norm<6, 3>(fbar, n);
    const Eigen::Vector3d near = best.lambda + Eigen::Vector3d::Random();
    const Eigen::Vector3d got = Dist<6>::min_infinity_lambda(fbar, n, near, 5.0);
    const double at_near = infinity_norm<6, 3>(fbar, n, near);
    if (at_near <= best.value + 5.0) {
      EXPECT_LT((got - near).norm(), 1e-12);
    } else {
      EXPECT_NEAR((infinity_norm<6, 3>(fbar, n, got)), best.value + 5.0, 1e-9 * (1.0 + best.value));
    }
  }
}

TEST(NullSpaceDistribution, ASingularJacobianGivesNoForces) {
  Dist<5>::JacobianM jm;
  jm << 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0;  // rank 1
  Dist<5> dist(750.0);
  const DistributionOf<5> d =
      dist.distribute(Strategy::min_infinity, jm, Dist<5>::WrenchM(1, 2, 3));
  EXPECT_TRUE(d.singular);
  EXPECT_TRUE(d.forces.isZero());
  Dist<5>::JacobianM nan = Dist<5>::JacobianM::Ones();
  nan(2, 1) = std::nan("");
  EXPECT_TRUE(dist.distribute(Strategy::min_infinity, nan, Dist<5>::WrenchM(1, 2, 3)).singular);
}

}  // namespace
}  // namespace archi
