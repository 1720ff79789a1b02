#pragma once
// Random inputs for the model's property tests and for the benchmarks: poses a machine may
// be at (four full turns of θ each way) and wrenches, from one seeded engine so that a
// failure can be replayed.
#include <cstdint>
#include <random>

#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"
#include "archi/model/workspace.hpp"

namespace archi::test {

class RandomCases {
 public:
  explicit RandomCases(std::uint64_t seed, const Machine& machine = Machine{})
      : engine_(seed), machine_(machine) {}

  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(engine_);
  }

  /// A pose check_workspace accepts: rejection sampling over a box that holds the workspace.
  Pose pose() {
    for (;;) {
      const Pose x(uniform(0.4, 1.9), uniform(-0.9, -0.1), uniform(-4.0 * kPi, 4.0 * kPi));
      if (check_workspace(machine_, x).ok()) return x;
    }
  }

  /// F_nac with |Fx|, |Fy| ≤ force_N and |Mz| ≤ moment_Nm.
  Wrench wrench(double force_N = 300.0, double moment_Nm = 200.0) {
    return Wrench(uniform(-force_N, force_N), uniform(-force_N, force_N),
                  uniform(-moment_Nm, moment_Nm));
  }

  /// A pose rate with |ẋ|, |ẏ| ≤ 1.5 m/s and |θ̇| ≤ 2 rev/s (the paper's move).
  PoseRate pose_rate() {
    return PoseRate(uniform(-1.5, 1.5), uniform(-1.5, 1.5), uniform(-4.0 * kPi, 4.0 * kPi));
  }

 private:
  std::mt19937_64 engine_;
  Machine machine_;
};

}  // namespace archi::test
