// Minimum infinity norm (paper III.3) against two references that share nothing with the
// 12-candidate algorithm: a dense scan over λ refined by golden section on the convex
// function, and the same problem as a linear program solved by GLPK, which does not even use
// the null vector. Then the continuity rule where the optimum is flat or nearly so.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "archi/distribution/force_distribution.hpp"
#include "archi/model/jacobian.hpp"
#include "glpk_chebyshev.hpp"
#include "random_cases.hpp"

namespace archi {
namespace {

double norm_at(const DriveForces& fbar, const DriveVector& k, double lambda) {
  return (fbar + lambda * k).cwiseAbs().maxCoeff();
}

// min over λ of ‖F̄ + λk‖∞. At the optimum ‖F̄ + λk‖∞ ≤ ‖F̄‖∞ (λ = 0), and some |k_i| ≥ 1/2
// (k is a unit 4-vector), so |λ| ≤ 4‖F̄‖∞: scan that, then golden section on the two cells
// around the best sample, where the convex function has its minimum.
struct ScanResult {
  double lambda;
  double value;
};
ScanResult scan_minimum(const DriveForces& fbar, const DriveVector& k) {
  const double span = 4.0 * fbar.cwiseAbs().maxCoeff() + 1e-9;
  constexpr int kSamples = 2000;
  const double step = 2.0 * span / kSamples;
  int best = 0;
  for (int i = 1; i <= kSamples; ++i)
    if (norm_at(fbar, k, -span + i * step) < norm_at(fbar, k, -span + best * step)) best = i;
  double lo = -span + (best - 1) * step, hi = -span + (best + 1) * step;
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int n = 0; n < 200 && hi - lo > 1e-14 * (1.0 + std::abs(lo)); ++n) {
    const double a = hi - ratio * (hi - lo), b = lo + ratio * (hi - lo);
    if (norm_at(fbar, k, a) <= norm_at(fbar, k, b))
      hi = b;
    else
      lo = a;
  }
  const double lambda = 0.5 * (lo + hi);
  return {lambda, norm_at(fbar, k, lambda)};
}

// The interval of λ around `inside` where ‖F̄ + λk‖∞ ≤ level, by bisection on that predicate.
struct Interval {
  double lo, hi;
};
Interval level_interval(const DriveForces& fbar, const DriveVector& k, double level,
                        double inside) {
  auto edge = [&](double direction) {
    double in = inside, out = inside + direction;
    while (norm_at(fbar, k, out) <= level) out = inside + 2.0 * (out - inside);
    for (int n = 0; n < 200; ++n) {
      const double mid = 0.5 * (in + out);
      (norm_at(fbar, k, mid) <= level ? in : out) = mid;
    }
    return in;
  };
  return {edge(-1.0), edge(1.0)};
}

TEST(MinInfinityNorm, EqualsADenseScanAndTheLinearProgram) {
  const Geometry g;
  test::GlpkChebyshev lp;
  test::RandomCases random(31);
  double worst_scan = 0.0, worst_lp = 0.0;
  for (int n = 0; n < 10000; ++n) {
    const Pose x = random.pose();
    const Jacobian jm = *jacobian(g, x);
    const Wrench w = random.wrench();
    const DriveForces fbar = ForceDistribution::min_euclidean(jm, w);
    const DriveVector k = null_vector(jm);
    const double lambda = ForceDistribution::min_infinity_lambda(fbar, k, 0.0, 0.0);
    const double ours = norm_at(fbar, k, lambda);

    const ScanResult scan = scan_minimum(fbar, k);
    const auto reference = lp.solve(jm, w);
    ASSERT_TRUE(reference) << "GLPK found no optimum at " << x.transpose();
    ASSERT_LT((jm.transpose() * reference->forces - w).norm(), 1e-9 * w.norm());
    ASSERT_NEAR(reference->forces.cwiseAbs().maxCoeff(), reference->peak, 1e-9 * reference->peak);

    EXPECT_NEAR(ours, scan.value, 1e-9 * scan.value)
        << "at " << x.transpose() << ", wrench " << w.transpose();
    EXPECT_NEAR(ours, reference->peak, 1e-9 * reference->peak)
        << "at " << x.transpose() << ", wrench " << w.transpose();
    worst_scan = std::max(worst_scan, std::abs(ours - scan.value) / scan.value);
    worst_lp = std::max(worst_lp, std::abs(ours - reference->peak) / reference->peak);
  }
  std::ostringstream worst;
  worst << std::scientific << worst_scan << " (scan), " << worst_lp << " (GLPK)";
  RecordProperty("worst_relative_difference", worst.str());
}

// distribute() with its default continuity slack and no rate bound, called cycle after cycle
// so that its previous λ moves about: never more than the slack above the optimum, never below.
TEST(MinInfinityNorm, DistributeStaysWithinTheSlackOfTheOptimum) {
  const Machine m;
  ForceDistribution distribution(m, ForceDistribution::kDefaultContinuitySlack, 0.0);
  const double slack = ForceDistribution::kDefaultContinuitySlack;
  test::GlpkChebyshev lp;
  test::RandomCases random(32);
  int used_slack = 0;
  for (int n = 0; n < 10000; ++n) {
    const Pose x = random.pose();
    const Jacobian jm = *jacobian(m.geometry, x);
    const Wrench w = random.wrench(n % 2 ? 300.0 : 30.0, n % 2 ? 200.0 : 5.0);
    const double best = lp.solve(jm, w)->peak;
    const Distribution d = distribution.distribute(Strategy::min_infinity, x, jm, w);
    EXPECT_LE(d.peak, best + slack + 1e-9 * best)
        << "at " << x.transpose() << ", wrench " << w.transpose();
    EXPECT_GE(d.peak, best - 1e-9 * best);
    if (d.peak > best + 1e-6) ++used_slack;
  }
  EXPECT_GT(used_slack, 0) << "the slack was never used: this test cannot see it";
}

// With a rate bound, and a force limit that random wrenches often reach: where the optimum
// is within the limit the forces are too, whatever the rate bound asks; λ moves by at most the
// bound unless the limit forced it (then a drive is at the limit); where even the optimum is
// above the limit, the slack alone bounds the peak.
TEST(MinInfinityNorm, TheRateBoundNeverGivesUpTheLimit) {
  Machine m;
  m.limits.drive_force = 150.0;
  const double slack = ForceDistribution::kDefaultContinuitySlack, rate = 2.0;
  ForceDistribution distribution(m, slack, rate);
  test::GlpkChebyshev lp;
  test::RandomCases random(34);
  int bounded = 0, forced = 0, infeasible = 0;
  double previous = 0.0;
  Pose x = random.pose();
  for (int n = 0; n < 10000; ++n) {
    // Small steps of pose and wrench most of the time, so that the rate bound holds λ back
    // from an optimum that moves; now and then a jump.
    if (n % 50 == 0) x = random.pose();
    const Jacobian jm = *jacobian(m.geometry, x);
    const Wrench w = random.wrench(n % 3 ? 250.0 : 120.0, n % 3 ? 150.0 : 20.0);
    const double best = lp.solve(jm, w)->peak;
    const Distribution d = distribution.distribute(Strategy::min_infinity, x, jm, w);
    const double tol = 1e-9 * (1.0 + best);
    if (best <= m.limits.drive_force) {
      EXPECT_LE(d.peak, m.limits.drive_force + tol)
          << "at " << x.transpose() << ", wrench " << w.transpose();
    } else {
      ++infeasible;
      EXPECT_LE(d.peak, best + slack + tol);
    }
    EXPECT_GE(d.peak, best - tol);
    if (n > 0) {
      const double moved = std::abs(d.internal - previous);
      if (moved > rate + 1e-9) {
        ++forced;  // only the limit may force that: a drive is at it
        EXPECT_NEAR(d.peak, best <= m.limits.drive_force ? m.limits.drive_force : best + slack,
                    1e-6)
            << "λ moved " << moved << " N at " << x.transpose() << ", wrench " << w.transpose();
      } else if (d.peak > best + slack + 1e-6) {
        ++bounded;  // held back by the rate bound, beyond the slack
      }
    }
    previous = d.internal;
  }
  EXPECT_GT(bounded, 100) << "the rate bound was never used: this test cannot see it";
  EXPECT_GT(forced, 10) << "the limit never overrode the rate bound: this test cannot see it";
  EXPECT_GT(infeasible, 10);
}

// After reset() the first call takes the slack rule's λ nearest 0, without a rate bound.
TEST(MinInfinityNorm, AfterAResetTheFirstLambdaIsNotRateBounded) {
  const Machine m;
  ForceDistribution bounded(m, 0.0, 1.0), exact(m, 0.0, 0.0);
  test::RandomCases random(35);
  for (int n = 0; n < 200; ++n) {
    const Pose x = random.pose();
    const Jacobian jm = *jacobian(m.geometry, x);
    const Wrench w = random.wrench();
    bounded.reset();
    exact.reset();
    EXPECT_NEAR(bounded.distribute(Strategy::min_infinity, x, jm, w).internal,
                exact.distribute(Strategy::min_infinity, x, jm, w).internal, 1e-9);
  }
}

// Among the λ within `slack` of the optimum, the one nearest the hint: the hint itself when
// it is inside that interval, else the interval's nearer end.
TEST(MinInfinityNorm, TakesTheLambdaNearestTheHintWithinTheSlack) {
  const Geometry g;
  test::RandomCases random(33);
  for (int n = 0; n < 3000; ++n) {
    const Jacobian jm = *jacobian(g, random.pose());
    const DriveForces fbar = ForceDistribution::min_euclidean(jm, random.wrench());
    const DriveVector k = null_vector(jm);
    const double slack = n % 3 == 0 ? 0.5 : 5.0;
    const ScanResult best = scan_minimum(fbar, k);
    const Interval within = level_interval(fbar, k, best.value + slack, best.lambda);
    const double hint = best.lambda + random.uniform(-3.0, 3.0) * (within.hi - within.lo);
    const double expected = std::clamp(hint, within.lo, within.hi);
    EXPECT_NEAR(ForceDistribution::min_infinity_lambda(fbar, k, hint, slack), expected,
                1e-6 * (1.0 + std::abs(expected)));
  }
}

// A flat minimum: at the θ where k_1 = 0 (found by bisection), make drive 1 carry most of the
// load. Its force is then the same for every λ, and the optimum is an interval of λ.
TEST(MinInfinityNorm, TakesTheLambdaNearestTheHintOnAFlatMinimum) {
  const Geometry g;
  auto k1 = [&](double theta) { return null_vector(*jacobian(g, Pose(1.15, -0.55, theta)))(0); };
  double lo = -kPi, hi = lo;
  while (hi < kPi && std::signbit(k1(hi)) == std::signbit(k1(lo))) hi += 0.01;
  ASSERT_LT(hi, kPi) << "k_1 never crosses zero";
  lo = hi - 0.01;
  for (int n = 0; n < 100; ++n) {
    const double mid = 0.5 * (lo + hi);
    (std::signbit(k1(mid)) == std::signbit(k1(lo)) ? lo : hi) = mid;
  }
  const Pose x(1.15, -0.55, 0.5 * (lo + hi));
  const Jacobian jm = *jacobian(g, x);
  const DriveVector k = null_vector(jm);
  ASSERT_LT(std::abs(k(0)), 1e-14);

  const Wrench w = jm.transpose() * DriveForces(500.0, 20.0, -30.0, 10.0);
  const DriveForces fbar = ForceDistribution::min_euclidean(jm, w);
  ASSERT_NEAR(std::abs(fbar(0)), 500.0, 1e-9);
  const ScanResult best = scan_minimum(fbar, k);
  ASSERT_NEAR(best.value, std::abs(fbar(0)), 1e-9) << "drive 1 is not dominant";
  const Interval flat = level_interval(fbar, k, best.value * (1.0 + 1e-13), best.lambda);
  ASSERT_GT(flat.hi - flat.lo, 100.0) << "the minimum is not flat";

  for (double hint : {flat.lo - 300.0, flat.lo - 1e-3, flat.lo + 0.3 * (flat.hi - flat.lo),
                      flat.hi - 1.0, flat.hi + 1e-3, flat.hi + 300.0}) {
    const double expected = std::clamp(hint, flat.lo, flat.hi);
    const double lambda = ForceDistribution::min_infinity_lambda(fbar, k, hint, 0.0);
    EXPECT_NEAR(lambda, expected, 1e-6)
        << "hint " << hint << " in [" << flat.lo << ", " << flat.hi << "]";
    EXPECT_NEAR(norm_at(fbar, k, lambda), best.value, 1e-9);
  }

  // distribute() takes its own previous λ as the hint, whatever strategy set it: a two-arm
  // cycle whose preload puts the internal force at λ_target, then a minimum infinity norm one
  // (no rate bound: λ goes there in one call).
  ForceDistribution distribution(Machine{}, 0.0, 0.0);
  auto internal_of = [&](double preload) {
    return null_vector(jm).dot(ForceDistribution::two_arm(g, x, w, preload));
  };
  const double per_newton = internal_of(1.0) - internal_of(0.0);
  for (double target : {flat.lo - 50.0, flat.lo + 0.7 * (flat.hi - flat.lo), flat.hi + 50.0}) {
    const double preload = (target - internal_of(0.0)) / per_newton;
    ASSERT_NEAR(distribution.distribute(Strategy::two_arm, x, jm, w, preload).internal, target,
                1e-6);
    EXPECT_NEAR(distribution.distribute(Strategy::min_infinity, x, jm, w).internal,
                std::clamp(target, flat.lo, flat.hi), 1e-6);
  }
}

// What is written to the drives is F = F̄ + friction + λk: the minimum infinity norm is that
// of the sum, checked against GLPK's LP of the same commanded peak (min ‖F‖∞ subject to
// J_mᵀ F = F_nac + J_mᵀ friction). Distributing the wrench first and adding friction after,
// as before, is often above it.
TEST(MinInfinityNorm, MinimisesThePeakOfWhatIsCommandedFrictionIncluded) {
  const Machine m;
  test::GlpkChebyshev lp;
  test::RandomCases random(41);
  int worse_after = 0;
  for (int n = 0; n < 5000; ++n) {
    ForceDistribution exact(m, 0.0), after(m, 0.0);
    const Pose x = random.pose();
    const Jacobian jm = *jacobian(m.geometry, x);
    const Wrench w = random.wrench(n % 2 ? 300.0 : 30.0, n % 2 ? 200.0 : 5.0);
    DriveForces fric;
    for (int i = 0; i < kDrives; ++i) fric(i) = random.uniform(-15.0, 15.0);
    const Distribution d = exact.distribute(Strategy::min_infinity, x, jm, w, 0.0, fric);
    const double best = lp.solve(jm, w + jm.transpose() * fric)->peak;
    ASSERT_NEAR(d.peak, best, 1e-9 * (1.0 + best))
        << "at " << x.transpose() << ", wrench " << w.transpose();
    EXPECT_NEAR(d.peak, d.forces.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((jm.transpose() * (d.forces - fric) - w).norm(), 1e-9 * (1.0 + w.norm()));
    EXPECT_NEAR(d.internal, null_vector(jm).dot(d.forces - fric), 1e-9 * (1.0 + best));
    const DriveForces old = after.distribute(Strategy::min_infinity, x, jm, w).forces + fric;
    EXPECT_GE(old.cwiseAbs().maxCoeff(), best - 1e-9 * (1.0 + best));
    if (old.cwiseAbs().maxCoeff() > best + 0.1) ++worse_after;
    // The other strategies add the friction to their own forces.
    for (Strategy s : {Strategy::min_euclidean, Strategy::two_arm}) {
      ForceDistribution a(m, 0.0), b(m, 0.0);
      EXPECT_LT((a.distribute(s, x, jm, w, 20.0, fric).forces -
                 (b.distribute(s, x, jm, w, 20.0).forces + fric))
                    .cwiseAbs()
                    .maxCoeff(),
                1e-9);
    }
  }
  EXPECT_GT(worse_after, 500) << "friction after the optimum was rarely worse: the test is weak";
}

// A rank-deficient or non-finite J_m has no null vector: zero and a flag, never 0/0.
TEST(NullVector, SingularJacobianGivesZeroAndAFlag) {
  const Geometry g;
  const Jacobian good = *jacobian(g, Pose(1.15, -0.55, 0.3));
  bool singular = true;
  const DriveVector k = null_vector(good, &singular);
  EXPECT_FALSE(singular);
  EXPECT_NEAR(k.norm(), 1.0, 1e-12);
  Jacobian rank2 = good;
  rank2.col(2) = 2.0 * rank2.col(1);
  Jacobian nan = good;
  nan(2, 1) = NAN;
  for (const Jacobian& jm : {Jacobian(Jacobian::Zero()), rank2, nan}) {
    singular = false;
    const DriveVector z = null_vector(jm, &singular);
    EXPECT_TRUE(singular);
    EXPECT_TRUE(z.allFinite());
    EXPECT_EQ(z.norm(), 0.0);
  }
}

// Nothing non-finite reaches the distribution's history: a NaN wrench, NaN friction or a
// singular J_m gives zero forces with `singular`, and the next good call is as if it had not
// happened (before, one NaN made every later λ NaN until reset()).
TEST(MinInfinityNorm, ANonFiniteInputNeverReachesTheHistory) {
  const Machine m;
  const Pose x(1.15, -0.55, 0.3);
  const Jacobian jm = *jacobian(m.geometry, x);
  const Wrench w(40.0, -30.0, 2.0);
  Jacobian rank2 = jm;
  rank2.col(2) = rank2.col(1);
  ForceDistribution reference(m);
  const Distribution first = reference.distribute(Strategy::min_infinity, x, jm, w);
  const Distribution expected = reference.distribute(Strategy::min_infinity, x, jm, 1.01 * w);
  for (int bad = 0; bad < 4; ++bad) {
    for (Strategy s : {Strategy::min_infinity, Strategy::min_euclidean, Strategy::two_arm}) {
      ForceDistribution d(m);
      ASSERT_EQ(d.distribute(Strategy::min_infinity, x, jm, w).internal, first.internal);
      const Wrench nan_wrench(NAN, 0.0, 0.0);
      DriveForces nan_friction = DriveForces::Zero();
      nan_friction(1) = INFINITY;
      const Distribution b = bad == 0   ? d.distribute(s, x, jm, nan_wrench)
                             : bad == 1 ? d.distribute(s, x, jm, w, 0.0, nan_friction)
                             : bad == 2 ? d.distribute(s, x, rank2, w)
                                        : d.distribute(s, x, jm, w, NAN);
      EXPECT_TRUE(b.singular) << bad;
      EXPECT_TRUE(b.wrench_infeasible) << bad;
      EXPECT_TRUE(b.forces.allFinite()) << bad;
      EXPECT_EQ(b.forces.norm(), 0.0) << bad;
      EXPECT_EQ(b.internal, first.internal) << bad;
      const Distribution after = d.distribute(Strategy::min_infinity, x, jm, 1.01 * w);
      EXPECT_FALSE(after.singular);
      EXPECT_TRUE(after.forces.allFinite()) << bad;
      EXPECT_EQ(after.internal, expected.internal) << bad;
    }
  }
}

}  // namespace
}  // namespace archi
