#include "archi/distribution/force_distribution.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "archi/model/jacobian.hpp"
#include "archi/model/kinematics.hpp"

namespace archi {
namespace {

constexpr std::array<std::string_view, kStrategies> kNames = {"two-arm", "euclidean", "infinity"};

double infinity_norm(const DriveForces& fbar, const DriveVector& k, double lambda) {
  return (fbar + lambda * k).cwiseAbs().maxCoeff();
}

// min over λ of ‖F̄ + λk‖∞. The optimum is a crossing of two lines ±(F̄_i + λ k_i):
// λ = −(F̄_i − F̄_j)/(k_i − k_j) or λ = −(F̄_i + F̄_j)/(k_i + k_j). Σ k_i = 0, so the norm
// grows without bound on both sides and the minimum exists.
double min_infinity_norm(const DriveForces& fbar, const DriveVector& k) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kDrives; ++i) {
    for (int j = i + 1; j < kDrives; ++j) {
      for (double sign : {-1.0, 1.0}) {
        const double den = k(i) + sign * k(j);
        if (den == 0.0) continue;
        const double lambda = -(fbar(i) + sign * fbar(j)) / den;
        best = std::min(best, infinity_norm(fbar, k, lambda));
      }
    }
  }
  return best;
}

// The λ with ‖F̄ + λk‖∞ ≤ level: the intersection over the drives of |F̄_i + λ k_i| ≤ level,
// a little widened for rounding. Not empty for level ≥ the optimum.
struct LambdaInterval {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  double nearest(double near) const { return std::clamp(near, lo, std::max(lo, hi)); }
};
LambdaInterval within_level(const DriveForces& fbar, const DriveVector& k, double level) {
  level += 1e-12 * (1.0 + level);
  LambdaInterval out;
  for (int i = 0; i < kDrives; ++i) {
    if (k(i) == 0.0) continue;  // a flat line: below the level wherever the others are
    const double a = (-level - fbar(i)) / k(i), b = (level - fbar(i)) / k(i);
    out.lo = std::max(out.lo, std::min(a, b));
    out.hi = std::min(out.hi, std::max(a, b));
  }
  return out;
}

// Of the λ with ‖F̄ + λk‖∞ ≤ level, the one nearest `near`.
double nearest_within(const DriveForces& fbar, const DriveVector& k, double level, double near) {
  return within_level(fbar, k, level).nearest(near);
}

}  // namespace

std::string_view strategy_name(Strategy s) { return kNames[static_cast<int>(s)]; }

std::optional<Strategy> parse_strategy(std::string_view name) {
  for (int i = 0; i < kStrategies; ++i)
    if (kNames[i] == name) return static_cast<Strategy>(i);
  return std::nullopt;
}

ForceDistribution::ForceDistribution(const Machine& machine, double continuity_slack,
                                     double lambda_rate)
    : geometry_(machine.geometry),
      force_limit_(machine.limits.drive_force),
      continuity_slack_(continuity_slack),
      lambda_rate_(lambda_rate) {}

double ForceDistribution::continuous_lambda(const DriveForces& base, const DriveVector& k,
                                            double best) const {
  // Where the optimum is within the limit, the limit bounds every λ; where it is not (the
  // controller will scale the forces down anyway) the slack is taken in full.
  const bool feasible = best <= force_limit_;
  const double hard = feasible ? force_limit_ : best + continuity_slack_;
  const double target_level = std::min(best + continuity_slack_, hard);
  const double near = have_lambda_ ? lambda_ : 0.0;
  const double target = within_level(base, k, target_level).nearest(near);
  if (!have_lambda_ || !(lambda_rate_ > 0.0)) return target;
  // The rate bound gives up the slack's optimality for as long as it takes, never the limit:
  // the step toward the target is at most lambda_rate, then kept where ‖F‖∞ ≤ hard.
  const double step = std::clamp(target - near, -lambda_rate_, lambda_rate_);
  return within_level(base, k, hard).nearest(near + step);
}

DriveForces ForceDistribution::min_euclidean(const Jacobian& jm, const Wrench& wrench) {
  // F_d = J_mᵀ⁺ F_nac = J_m (J_mᵀ J_m)⁻¹ F_nac; the 3×3 inverse is Eigen's closed form.
  const Eigen::Matrix3d normal = jm.transpose() * jm;
  return jm * (normal.inverse() * wrench);
}

DriveForces ForceDistribution::two_arm(const Geometry& g, const Pose& x, const Wrench& wrench,
                                       double preload) {
  // f = [f1x, f1y, f2x, f2y], the forces of arms A and B on the nacelle at B12 and B34.
  const double c = std::cos(x.z()), s = std::sin(x.z()), d = g.half_width;
  Eigen::Matrix4d jf;
  jf << 1, 0, 1, 0,                  //  f1 + f2 = (Fx, Fy)
      0, 1, 0, 1,                    //
      d * s, -d * c, -d * s, d * c,  //  moment about C = Mz
      c, s, -c, -s;                  //  (f1 − f2)·u = P
  const Eigen::Vector4d f =
      jf.inverse() * Eigen::Vector4d(wrench.x(), wrench.y(), wrench.z(), preload);
  // Per sub-robot, J_v ḃ = J_q q̇ with row i of J_v = (B − P_i)ᵀ, J_q = diag((B − P_i)_x),
  // P_i the drive's point on the rail, so B − P_i = (−σ_i s_i, y_b); statics
  // F_d = (J_v⁻¹ J_q)ᵀ f.
  const ArmJoints b = arm_joints(g, x);
  DriveForces fd;
  for (int sub = 0; sub < 2; ++sub) {
    const Eigen::Vector2d& joint = sub == 0 ? b.b12 : b.b34;
    Eigen::Matrix2d jv, jq = Eigen::Matrix2d::Zero();
    for (int r = 0; r < 2; ++r) {
      const int i = 2 * sub + r;
      const double reach = std::sqrt(g.arm_length[i] * g.arm_length[i] - joint.y() * joint.y());
      const Eigen::Vector2d arm(-kDriveSide[i] * reach, joint.y());
      jv.row(r) = arm.transpose();
      jq(r, r) = arm.x();
    }
    fd.segment<2>(2 * sub) = (jv.inverse() * jq).transpose() * f.segment<2>(2 * sub);
  }
  return fd;
}

double ForceDistribution::min_infinity_lambda(const DriveForces& fbar, const DriveVector& k,
                                              double near, double slack) {
  return nearest_within(fbar, k, min_infinity_norm(fbar, k) + slack, near);
}

Distribution ForceDistribution::distribute(Strategy strategy, const Pose& x, const Jacobian& jm,
                                           const Wrench& wrench, double preload,
                                           const DriveForces& friction) {
  Distribution out;
  bool singular = false;
  const DriveVector k = null_vector(jm, &singular);
  // Every F_d with J_mᵀ (F_d − friction) = F_nac is F̄ + friction + λ·k.
  const DriveForces base = singular ? DriveForces(DriveForces::Zero())
                                    : DriveForces(min_euclidean(jm, wrench) + friction);
  auto undefined = [&] {
    Distribution none;  // zero forces; the history keeps its last finite λ
    none.internal = lambda_;
    none.wrench_infeasible = true;
    none.singular = true;
    return none;
  };
  if (singular || !base.allFinite() || !std::isfinite(preload)) return undefined();
  const double best = min_infinity_norm(base, k);
  const double lambda_inf = continuous_lambda(base, k, best);
  switch (strategy) {
    case Strategy::two_arm:
      out.forces = two_arm(geometry_, x, wrench, preload) + friction;
      break;
    case Strategy::min_euclidean:
      out.forces = base;
      break;
    case Strategy::min_infinity:
      out.forces = base + lambda_inf * k;
      break;
  }
  if (!out.forces.allFinite()) return undefined();
  out.internal = k.dot(out.forces - friction);  // F̄ ⟂ k, so the null-space part is k·F
  out.peak = out.forces.cwiseAbs().maxCoeff();
  out.exceeds_limit = out.peak > force_limit_;
  out.wrench_infeasible = best > force_limit_;
  lambda_ = out.internal;
  have_lambda_ = true;
  return out;
}

}  // namespace archi
