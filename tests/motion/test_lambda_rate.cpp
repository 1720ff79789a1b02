// The continuity of the minimum infinity norm where the old rule lost it: at the force limit,
// and on a fast half turn where λ swept 6 N per tick (docs/model.md, "Continuity").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "archi/distribution/force_distribution.hpp"
#include "archi/model/dynamics.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/motion/simulation.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

const Segment kPaperMove =
    line_segment(Pose(0.95, -0.5, kPi / 2.0), Pose(1.35, -0.65, 0.0), 0.4, Profile::sine_ramp);

// λ and the optimum along the paper's move at 500 µs ticks, open loop (the trajectory's
// inverse dynamics), on `m`.
struct Along {
  std::vector<double> lambda, peak, best;
};
Along distribute_along(const Machine& m, double slack, double rate) {
  ForceDistribution dist(m, slack, rate);
  Along out;
  for (double t = 0.0; t <= kPaperMove.duration + 1e-12; t += 0.0005) {
    const Setpoint sp = sample(kPaperMove, t);
    const Jacobian jm = *jacobian(m.geometry, sp.pose);
    const Wrench w = *inverse_dynamics(m, sp.pose, sp.velocity, sp.acceleration);
    const Distribution d = dist.distribute(Strategy::min_infinity, sp.pose, jm, w);
    const DriveForces fbar = ForceDistribution::min_euclidean(jm, w);
    const DriveVector k = null_vector(jm);
    out.lambda.push_back(d.internal);
    out.peak.push_back(d.peak);
    out.best.push_back((fbar + ForceDistribution::min_infinity_lambda(fbar, k, 0.0, 0.0) * k)
                           .cwiseAbs()
                           .maxCoeff());
  }
  return out;
}

std::size_t largest_jump(const std::vector<double>& v) {
  std::size_t at = 1;
  for (std::size_t k = 1; k < v.size(); ++k)
    if (std::abs(v[k] - v[k - 1]) > std::abs(v[at] - v[at - 1])) at = k;
  return at;
}

// At t ≈ 0.22 s of the paper's move the optimum is flat and its exact λ jumps (the slack
// removes that, test_paper_move.cpp). With the force limit just below the optimum there, the
// old rule clamped the slack to zero and the jump came back; the limit is lost there anyway
// (the controller scales the forces), so continuity is kept.
TEST(LambdaContinuity, AtTheLimitTheFlatOptimumDoesNotMakeLambdaJump) {
  const Machine nominal;
  const Along exact = distribute_along(nominal, 0.0, 0.0);
  const std::size_t jump = largest_jump(exact.lambda);
  ASSERT_GT(std::abs(exact.lambda[jump] - exact.lambda[jump - 1]), 2.0);
  for (const double below : {0.05, 0.3, 2.0}) {
    Machine m;
    m.limits.drive_force = exact.best[jump] - below;
    for (const double rate : {0.0, ForceDistribution::kDefaultLambdaRate}) {
      const Along a = distribute_along(m, ForceDistribution::kDefaultContinuitySlack, rate);
      EXPECT_LT(std::abs(a.lambda[jump] - a.lambda[jump - 1]), 0.5)
          << below << " N below the optimum, rate " << rate;
      for (std::size_t k = 0; k < a.peak.size(); ++k) {
        // Within the limit where the optimum is (and within the slack without a rate bound).
        const double bound = a.best[k] > m.limits.drive_force ? a.best[k] + 0.5
                             : rate > 0.0                     ? m.limits.drive_force
                                          : std::min(m.limits.drive_force, a.best[k] + 0.5);
        ASSERT_LE(a.peak[k], bound + 1e-9) << "tick " << k;
      }
    }
  }
}

// The half turn while crossing (0.5 s), closed loop on the plant: with the default bound λ
// moves at most 2 N per tick; without it, it sweeps several times faster. The limit (750 N)
// is far, so the bound holds everywhere, and the peak force grows by little.
TEST(LambdaContinuity, AFastHalfTurnSweepsLambdaNoFasterThanTheBound) {
  const Segment half_turn = line_segment(Pose(0.95, -0.5, 0), Pose(1.35, -0.65, kPi), 0.5);
  auto run = [&](double rate, double* peak) {
    MachineConfig cfg;
    cfg.control.lambda_rate = rate;
    const SimulationResult r = simulate(cfg, half_turn);
    EXPECT_TRUE(r.ran()) << r.plan.reason;
    double sweep = 0.0;
    for (std::size_t k = 1; k < r.samples.size(); ++k)
      sweep = std::max(sweep, std::abs(r.samples[k].internal - r.samples[k - 1].internal));
    *peak = r.peaks.max_drive_force;
    return sweep;
  };
  double bounded_peak = 0.0, free_peak = 0.0;
  const double bounded = run(ForceDistribution::kDefaultLambdaRate, &bounded_peak);
  const double free = run(0.0, &free_peak);
  RecordProperty("lambda_sweep_N_per_tick_bounded", std::to_string(bounded));
  RecordProperty("lambda_sweep_N_per_tick_free", std::to_string(free));
  EXPECT_GT(free, 2.0 * ForceDistribution::kDefaultLambdaRate) << "nothing to bound here";
  EXPECT_LE(bounded, ForceDistribution::kDefaultLambdaRate + 1e-9);
  EXPECT_LE(bounded_peak, free_peak + 10.0);
}

}  // namespace
}  // namespace archi
