#pragma once
// The minimum infinity norm force distribution as a linear program solved by GLPK: the
// independent reference of the tests and the peer of the benchmark. It knows nothing of the
// null vector:
//
//   minimise t  over F_d ∈ R⁴ (free), t (free)
//   subject to  J_mᵀ F_d = F_nac,   −t ≤ F_di ≤ t   (i = 1..4)
#include <optional>

#include "archi/model/pose.hpp"
#include "glpk_chebyshev_n.hpp"

namespace archi::test {

/// ARCHI's case of GlpkChebyshevN: four drives, three degrees of freedom.
class GlpkChebyshev {
 public:
  struct Solution {
    double peak = 0.0;  ///< t at the optimum: min ‖F_d‖∞ (N)
    DriveForces forces = DriveForces::Zero();
  };

  /// The optimum, or nothing if GLPK does not find one.
  std::optional<Solution> solve(const Jacobian& jm, const Wrench& wrench) {
    const std::optional<GlpkChebyshevN::Solution> s = lp_.solve(jm, wrench);
    if (!s) return std::nullopt;
    return Solution{s->peak, s->forces};
  }

 private:
  GlpkChebyshevN lp_{kDrives, kDof};
};

}  // namespace archi::test
