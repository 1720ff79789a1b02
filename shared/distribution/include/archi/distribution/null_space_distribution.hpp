#pragma once
// Force distribution for a machine of M drives and Dof degrees of freedom, a null space of
// R = M − Dof ≤ 3 dimensions (machines with 5 or 6 drives for 3 degrees of freedom, cable
// robots): the minimum Euclidean and the minimum infinity norm, with the force limit, the
// continuity slack and λ's rate bound of ForceDistribution (docs/model.md, "A null space of
// more than one dimension"). The same calls as ForceDistribution, for any size; ARCHI itself
// (M = 4, R = 1) keeps ForceDistribution and its 12-candidate fast path. The two-arm
// strategy is ARCHI's geometry and is not offered here.
//
// The solutions of J_mᵀ F = F_nac are F̄ + N λ, F̄ = J_mᵀ⁺ F_nac, N an orthonormal basis of
// Ker(J_mᵀ) (Householder QR of J_m). N is not unique for R > 1, so the
// history is kept as the null-space force N λ (an M-vector), and read back in the next
// tick's basis: continuity does not depend on how the basis turns.
#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

#include "archi/distribution/chebyshev.hpp"
#include "archi/distribution/force_distribution.hpp"

namespace archi {

template <int M>
struct DistributionOf {
  Eigen::Matrix<double, M, 1> forces = Eigen::Matrix<double, M, 1>::Zero();  ///< F_d (N)
  /// N λ: the null-space (internal) part of F_d − friction (N per drive).
  Eigen::Matrix<double, M, 1> internal = Eigen::Matrix<double, M, 1>::Zero();
  double peak = 0.0;  ///< ‖F_d‖∞ (N)
  bool exceeds_limit = false;
  bool wrench_infeasible = false;  ///< even the optimum is above the limit
  bool singular = false;           ///< J_m not of rank Dof, or an input not finite: zero forces
};

template <int M, int Dof>
class NullSpaceDistribution {
 public:
  static constexpr int kNull = M - Dof;
  static_assert(kNull >= 1 && kNull <= 3, "a null space of 1 to 3 dimensions");
  using Forces = Eigen::Matrix<double, M, 1>;
  using JacobianM = Eigen::Matrix<double, M, Dof>;
  using WrenchM = Eigen::Matrix<double, Dof, 1>;
  using NullBasis = Eigen::Matrix<double, M, kNull>;
  using Lambda = NullCoordinates<kNull>;

  /// `force_limit` per drive (N); `continuity_slack` and `lambda_rate` (N per call, per tick;
  /// here the Euclidean length of the change of N λ) as in ForceDistribution.
  explicit NullSpaceDistribution(
      double force_limit, double continuity_slack = ForceDistribution::kDefaultContinuitySlack,
      double lambda_rate = ForceDistribution::kDefaultLambdaRate)
      : force_limit_(force_limit), continuity_slack_(continuity_slack), lambda_rate_(lambda_rate) {}

  /// An orthonormal basis of Ker(J_mᵀ); false where J_m is not of rank Dof. Householder QR
  /// of J_m: reflections H_k = I − u_k u_kᵀ (‖u_k‖² = 2) that zero column k below the
  /// diagonal, J_m = H_0 ⋯ H_{Dof−1} [R; 0]; the last R columns of Q = H_0 ⋯ H_{Dof−1} are
  /// orthogonal to J_m's columns: N = Q [0; I]. Fixed sizes, orthonormal to rounding.
  static bool null_basis(const JacobianM& jm, NullBasis* basis) {
    if (!jm.allFinite()) return false;
    const double scale = jm.cwiseAbs().maxCoeff();
    if (!(scale > 0.0)) return false;
    const double rank_floor = 1e-10 * scale * std::sqrt(double(M));
    JacobianM a = jm;
    JacobianM reflections;
    for (int k = 0; k < Dof; ++k) {
      Forces u = a.col(k);
      for (int i = 0; i < k; ++i) u(i) = 0.0;
      const double norm = u.norm();  // |R_kk|: column k's part orthogonal to the ones before
      if (!(norm > rank_floor)) return false;
      const double diagonal = u(k);
      u(k) += diagonal < 0.0 ? -norm : norm;  // away from cancellation
      u *= 1.0 / std::sqrt(norm * (norm + std::abs(diagonal)));
      reflections.col(k) = u;
      for (int j = k + 1; j < Dof; ++j) a.col(j) -= u.dot(a.col(j)) * u;
    }
    NullBasis n = NullBasis::Zero();
    n.template bottomRows<kNull>().setIdentity();
    for (int k = Dof - 1; k >= 0; --k)
      for (int c = 0; c < kNull; ++c)
        n.col(c) -= reflections.col(k).dot(n.col(c)) * reflections.col(k);
    *basis = n;
    return true;
  }

  /// F̄ = J_m (J_mᵀ J_m)⁻¹ F_nac (paper eq. 10).
  static Forces min_euclidean(const JacobianM& jm, const WrenchM& wrench) {
    const Eigen::Matrix<double, Dof, Dof> normal = jm.transpose() * jm;
    return jm * (normal.inverse() * wrench);  // Eigen's closed-form 3×3 inverse
  }

  /// λ in `basis` minimising ‖fbar + N λ‖∞; among those within `slack` of the optimum, the
  /// first from `near` toward the optimum (the nearest in one dimension). Real-time safe.
  static Lambda min_infinity_lambda(const Forces& fbar, const NullBasis& basis, const Lambda& near,
                                    double slack) {
    const ChebyshevSolution<kNull> best = min_infinity_norm<M, kNull>(fbar, basis);
    if (!best.ok) return near;
    return toward_level<M, kNull>(fbar, basis, near, best.lambda, best.value + slack);
  }

  /// The forces to command under `strategy` (min_euclidean or min_infinity; two_arm is
  /// refused as `singular`), friction included as in ForceDistribution::distribute.
  DistributionOf<M> distribute(Strategy strategy, const JacobianM& jm, const WrenchM& wrench,
                               const Forces& friction = Forces::Zero()) {
    DistributionOf<M> out;
    NullBasis n;
    const bool usable = strategy != Strategy::two_arm && wrench.allFinite() &&
                        friction.allFinite() && null_basis(jm, &n);
    const Forces base = usable ? Forces(min_euclidean(jm, wrench) + friction) : Forces::Zero();
    const ChebyshevSolution<kNull> best = usable && base.allFinite()
                                              ? min_infinity_norm<M, kNull>(base, n)
                                              : ChebyshevSolution<kNull>{};
    if (!best.ok) {
      out.singular = out.wrench_infeasible = true;
      out.internal = internal_;
      return out;
    }
    Lambda lambda = Lambda::Zero();
    if (strategy == Strategy::min_infinity) {
      const bool feasible = best.value <= force_limit_;
      const double hard = feasible ? force_limit_ : best.value + continuity_slack_;
      const double target_level = std::min(best.value + continuity_slack_, hard);
      const Lambda near = have_history_ ? Lambda(n.transpose() * internal_) : Lambda::Zero();
      const Lambda target = toward_level<M, kNull>(base, n, near, best.lambda, target_level);
      lambda = target;
      if (have_history_ && lambda_rate_ > 0.0) {
        const Lambda step = target - near;
        const double length = step.norm();
        if (length > lambda_rate_) {
          // The rate bound, never the limit: as far as the rate allows, then back within
          // the limit toward the optimum if that is outside it.
          const Lambda bounded = near + (lambda_rate_ / length) * step;
          lambda = toward_level<M, kNull>(base, n, bounded, best.lambda, hard);
        }
      }
    }
    out.forces = base + n * lambda;
    out.internal = n * lambda;
    out.peak = out.forces.cwiseAbs().maxCoeff();
    out.exceeds_limit = out.peak > force_limit_;
    out.wrench_infeasible = best.value > force_limit_;
    internal_ = out.internal;
    have_history_ = true;
    return out;
  }

  /// Forget the previous λ.
  void reset() {
    internal_.setZero();
    have_history_ = false;
  }

 private:
  double force_limit_;
  double continuity_slack_;
  double lambda_rate_;
  Forces internal_ = Forces::Zero();
  bool have_history_ = false;
};

}  // namespace archi
