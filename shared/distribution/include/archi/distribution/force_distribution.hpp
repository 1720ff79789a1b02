#pragma once
// Force distribution: which of the drive forces F_d with J_mᵀ F_d = F_nac to apply
// (paper III). The solutions form a line F_d = F̄ + λ·k, F̄ = J_mᵀ⁺ F_nac, k ∈ Ker(J_mᵀ).
#include <optional>
#include <string_view>

#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"

namespace archi {

enum class Strategy : int {
  two_arm = 0,        ///< paper III.1: (f1 − f2)·u = P, P the preload
  min_euclidean = 1,  ///< paper III.2: F_d = J_mᵀ⁺ F_nac
  min_infinity = 2,   ///< paper III.3: min over λ of max_i |F̄_i + λ k_i|
};
inline constexpr int kStrategies = 3;

/// "two-arm", "euclidean", "infinity": the names operators type.
std::string_view strategy_name(Strategy s);
std::optional<Strategy> parse_strategy(std::string_view name);

struct Distribution {
  DriveForces forces = DriveForces::Zero();  ///< F_d (N)
  /// λ: the null-space (internal) component, F_d = J_mᵀ⁺ F_nac + λ·k with k a unit vector.
  double internal = 0.0;
  double peak = 0.0;           ///< ‖F_d‖∞ (N)
  bool exceeds_limit = false;  ///< peak above the drive force limit
  /// Even the minimum infinity norm is above the limit: no strategy can produce this
  /// wrench, and the forces must be saturated.
  bool wrench_infeasible = false;
  /// J_m singular (no null vector) or the wrench or friction not finite: nothing can be
  /// distributed. Forces are zero, `wrench_infeasible` is set and the previous λ is kept.
  bool singular = false;
};

/// The three strategies at one pose. Stateless but for the previous λ of the minimum
/// infinity norm, which keeps its forces continuous where the optimum is not unique.
/// One instance per control loop; every call is real-time safe.
class ForceDistribution {
 public:
  /// `continuity_slack`: newtons the minimum infinity norm may give up to stay next to the
  /// previous cycle's λ, so that its forces never step where the optimum is flat or turns
  /// quickly (docs/model.md); never so many that a drive goes past the force limit when the
  /// optimum is within it. 0 gives the exact optimum every cycle.
  /// `lambda_rate`: the most λ of the minimum infinity norm may change from one call to the
  /// next (N per call, one call per tick); it may hold λ further from the optimum than the
  /// slack, but never where a drive would go past the force limit: when the two conflict the
  /// limit wins and λ steps. 0: no rate bound.
  explicit ForceDistribution(const Machine& machine,
                             double continuity_slack = kDefaultContinuitySlack,
                             double lambda_rate = kDefaultLambdaRate);

  /// The drive forces to command, F_d = F + friction with J_mᵀ F = `wrench`, at pose `x`
  /// with J_m = `jm` under `strategy`. `friction` is the drives' friction feed-forward: the
  /// minimum infinity norm minimises max_i |F̄_i + friction_i + λ k_i|, the peak of what is
  /// really commanded; the others add it to their F. `preload` is P (N) of the two-arm
  /// strategy: P > 0 compresses the nacelle. `internal` is λ = k·(F_d − friction). Never
  /// stores a non-finite λ.
  Distribution distribute(Strategy strategy, const Pose& x, const Jacobian& jm,
                          const Wrench& wrench, double preload = 0.0,
                          const DriveForces& friction = DriveForces::Zero());

  /// Paper eq. 10. Real-time safe.
  static DriveForces min_euclidean(const Jacobian& jm, const Wrench& wrench);

  /// Paper eq. 9: F_d = (J_v⁻¹ J_q)ᵀ J_f⁻¹ [F_nac; P], at a pose every arm reaches
  /// (one where jacobian() answers). Real-time safe.
  static DriveForces two_arm(const Geometry& g, const Pose& x, const Wrench& wrench,
                             double preload);

  /// λ minimising max_i |F̄_i + λ k_i| (paper III.3: the optimum is where two of the lines
  /// ±(F̄_i + λ k_i) cross, at most 12 candidates). Among λ within `slack` newtons of the
  /// optimum, the one nearest `near`: the continuity rule of docs/model.md for flat or
  /// nearly flat minima. Real-time safe.
  static double min_infinity_lambda(const DriveForces& fbar, const DriveVector& k, double near,
                                    double slack);

  static constexpr double kDefaultContinuitySlack = 0.5;  ///< N
  static constexpr double kDefaultLambdaRate = 2.0;       ///< N per call (tick)

  /// Forget the previous λ (after a stop, before a new move): the next call takes the λ
  /// of the slack rule nearest 0, without a rate bound.
  void reset() {
    lambda_ = 0.0;
    have_lambda_ = false;
  }

 private:
  // The continuity rule (docs/model.md, "Continuity"): λ of the minimum infinity norm of
  // F = base + λk, whose optimum is `best`, next to the previous λ.
  double continuous_lambda(const DriveForces& base, const DriveVector& k, double best) const;

  Geometry geometry_;
  double force_limit_;
  double continuity_slack_;
  double lambda_rate_;
  double lambda_ = 0.0;
  bool have_lambda_ = false;
};

}  // namespace archi
