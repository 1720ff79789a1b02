// archi-bench, model part: the per-tick functions of archi_model on precomputed random
// inputs (a different one each iteration), and GLPK on the identical minimum infinity norm
// problem as the peer of ForceDistribution. Run: archi-bench [--benchmark_filter=REGEX].
#include <benchmark/benchmark.h>

#include <cstddef>
#include <string>
#include <vector>

#include "../model/glpk_chebyshev.hpp"
#include "../model/glpk_chebyshev_n.hpp"
#include "../model/random_cases.hpp"
#include "archi/distribution/force_distribution.hpp"
#include "archi/distribution/null_space_distribution.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/model/kinematics.hpp"

namespace archi {
namespace {

// 1024 random cases: poses inside the workspace (full turns of θ), their drive positions and
// Jacobians, wrenches up to 300 N and 200 N·m, preloads. A power of two, so that the index
// wraps with a mask.
struct Cases {
  static constexpr std::size_t kCount = 1024;
  Geometry geometry;
  std::vector<Pose> poses;
  std::vector<DrivePositions> positions;
  std::vector<Jacobian> jacobians;
  std::vector<Wrench> wrenches;
  std::vector<double> preloads;

  Cases() {
    test::RandomCases random(2002);
    for (std::size_t n = 0; n < kCount; ++n) {
      poses.push_back(random.pose());
      positions.push_back(*inverse_kinematics(geometry, poses.back()));
      jacobians.push_back(*jacobian(geometry, poses.back()));
      wrenches.push_back(random.wrench());
      preloads.push_back(random.uniform(-100.0, 100.0));
    }
  }
  static std::size_t next(std::size_t& n) { return n++ & (kCount - 1); }
};

const Cases& cases() {
  static const Cases instance;
  return instance;
}

void BM_InverseKinematics(benchmark::State& state) {
  const Cases& c = cases();
  std::size_t n = 0;
  for (auto _ : state) {
    const std::size_t i = Cases::next(n);
    benchmark::DoNotOptimize(inverse_kinematics(c.geometry, c.poses[i]));
  }
}
BENCHMARK(BM_InverseKinematics);

// All four drives (least squares), `near` the true pose as in a control loop.
void BM_ForwardKinematics(benchmark::State& state) {
  const Cases& c = cases();
  std::size_t n = 0;
  for (auto _ : state) {
    const std::size_t i = Cases::next(n);
    benchmark::DoNotOptimize(forward_kinematics(c.geometry, c.positions[i], c.poses[i]));
  }
}
BENCHMARK(BM_ForwardKinematics);

void BM_Jacobian(benchmark::State& state) {
  const Cases& c = cases();
  std::size_t n = 0;
  for (auto _ : state) {
    const std::size_t i = Cases::next(n);
    benchmark::DoNotOptimize(jacobian(c.geometry, c.poses[i]));
  }
}
BENCHMARK(BM_Jacobian);

void BM_NullVector(benchmark::State& state) {
  const Cases& c = cases();
  std::size_t n = 0;
  for (auto _ : state) {
    const std::size_t i = Cases::next(n);
    benchmark::DoNotOptimize(null_vector(c.jacobians[i]));
  }
}
BENCHMARK(BM_NullVector);

void BM_TwoArm(benchmark::State& state) {
  const Cases& c = cases();
  std::size_t n = 0;
  for (auto _ : state) {
    const std::size_t i = Cases::next(n);
    benchmark::DoNotOptimize(
        ForceDistribution::two_arm(c.geometry, c.poses[i], c.wrenches[i], c.preloads[i]));
  }
}
BENCHMARK(BM_TwoArm);

void BM_MinEuclideanNorm(benchmark::State& state) {
  const Cases& c = cases();
  std::size_t n = 0;
  for (auto _ : state) {
    const std::size_t i = Cases::next(n);
    benchmark::DoNotOptimize(ForceDistribution::min_euclidean(c.jacobians[i], c.wrenches[i]));
  }
}
BENCHMARK(BM_MinEuclideanNorm);

// What a control tick pays for the minimum infinity norm: distribute(), with F̄, the null
// vector, the 12 candidates and the continuity rule.
void BM_MinInfinityNorm(benchmark::State& state) {
  const Cases& c = cases();
  ForceDistribution distribution(Machine{});
  std::size_t n = 0;
  for (auto _ : state) {
    const std::size_t i = Cases::next(n);
    benchmark::DoNotOptimize(
        distribution.distribute(Strategy::min_infinity, c.poses[i], c.jacobians[i], c.wrenches[i]));
  }
}
BENCHMARK(BM_MinInfinityNorm);

// The peer: the same problem as a linear program, GLPK's simplex with presolve, on a problem
// object built once (only J_mᵀ and F_nac change per call).
void BM_GlpkMinInfinityNorm(benchmark::State& state) {
  const Cases& c = cases();
  test::GlpkChebyshev lp;
  std::size_t n = 0;
  for (auto _ : state) {
    const std::size_t i = Cases::next(n);
    auto solution = lp.solve(c.jacobians[i], c.wrenches[i]);
    if (!solution) state.SkipWithError("GLPK found no optimum");
    benchmark::DoNotOptimize(solution);
  }
}
BENCHMARK(BM_GlpkMinInfinityNorm);

// A null space of R = M − 3 dimensions (M = 4, 5, 6 drives): 1024 random planar machines'
// J_m (rows (±1, a, b) as in tests/model/test_null_space_distribution.cpp) and wrenches.
template <int M>
struct NullSpaceCases {
  using Dist = NullSpaceDistribution<M, 3>;
  std::vector<typename Dist::JacobianM> jacobians;
  std::vector<typename Dist::WrenchM> wrenches;
  NullSpaceCases() {
    test::RandomCases random(2002 + M);
    for (std::size_t n = 0; n < Cases::kCount; ++n) {
      typename Dist::JacobianM jm;
      for (int i = 0; i < M; ++i)
        jm.row(i) << (random.uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0), random.uniform(-3.0, 3.0),
            random.uniform(-0.2, 0.2);
      jacobians.push_back(jm);
      wrenches.push_back(random.wrench());
    }
  }
};
template <int M>
const NullSpaceCases<M>& null_space_cases() {
  static const NullSpaceCases<M> c;
  return c;
}

// One solve from J_m and F_nac, as GLPK gets them: the null basis (QR), F̄, the exact
// minimum and the continuity rule (NullSpaceDistribution::distribute).
template <int M>
void BM_NullSpaceMinInfinityNorm(benchmark::State& state) {
  const auto& c = null_space_cases<M>();
  NullSpaceDistribution<M, 3> distribution(750.0);
  std::size_t n = 0;
  for (auto _ : state) {
    const std::size_t i = Cases::next(n);
    benchmark::DoNotOptimize(
        distribution.distribute(Strategy::min_infinity, c.jacobians[i], c.wrenches[i]));
  }
  state.SetLabel("R = " + std::to_string(M - 3));
}
BENCHMARK(BM_NullSpaceMinInfinityNorm<4>);
BENCHMARK(BM_NullSpaceMinInfinityNorm<5>);
BENCHMARK(BM_NullSpaceMinInfinityNorm<6>);

// The peer on the identical problems.
template <int M>
void BM_GlpkNullSpaceMinInfinityNorm(benchmark::State& state) {
  const auto& c = null_space_cases<M>();
  test::GlpkChebyshevN lp(M, 3);
  std::vector<Eigen::MatrixXd> jm(c.jacobians.begin(), c.jacobians.end());
  std::vector<Eigen::VectorXd> w(c.wrenches.begin(), c.wrenches.end());
  std::size_t n = 0;
  for (auto _ : state) {
    const std::size_t i = Cases::next(n);
    auto solution = lp.solve(jm[i], w[i]);
    if (!solution) state.SkipWithError("GLPK found no optimum");
    benchmark::DoNotOptimize(solution);
  }
  state.SetLabel("R = " + std::to_string(M - 3));
}
BENCHMARK(BM_GlpkNullSpaceMinInfinityNorm<4>);
BENCHMARK(BM_GlpkNullSpaceMinInfinityNorm<5>);
BENCHMARK(BM_GlpkNullSpaceMinInfinityNorm<6>);

}  // namespace
}  // namespace archi
