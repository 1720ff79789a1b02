#include "archi/trajectory/feed_constraints.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "archi/model/dynamics.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

// |u| at most this (1/s²): far above any feed the drives allow on a path of a real length, and
// it bounds the polytope so that its optimum is a vertex.
constexpr double kAccelerationBound = 1e7;

// A drive's force as an affine function of (u, x) with λ's coefficient.
struct AffineForce {
  double u = 0.0, x = 0.0, constant = 0.0, lambda = 0.0;
};

double tolerance(const FeedRow& r) { return 1e-9 * (1.0 + std::abs(r.bound)); }

// Adds `row` with c·√x on its left side: √x ≤ √x₀/2 + x/(2√x₀) (the tangent at x₀, above √x
// everywhere) where c > 0, √x ≥ x/√x_max (the chord up to the speed limit's x) where c < 0.
// Either way the row added implies the row with √x for every x the speed limit admits.
void add_with_root(FeedConstraints* out, FeedRow row, double c, double root0) {
  if (c > 0.0) {
    row.x += c / (2.0 * root0);
    row.bound -= c * root0 / 2.0;
  } else {
    row.x += c / std::sqrt(out->max_state);
  }
  out->add(row);
}

// The feed-change corners f² ∈ {0, 1}, ḟ = ±rate at one point: W = f²(W_u u + W_x x) + ḟ W_u √x
// + W_0 (the velocity x′√x times M is W_u √x), so F̄ = f²(f_u u + f_x x) + ḟ f_u √x + f_0.
// Two-arm and Euclidean: their F plus friction between its bounds (`friction_x_lo` x +
// `friction_lo` and the same with `hi`), drive by drive. Minimum infinity norm:
// the plan check's bound, |F̄_i + λk_i| ≤ F_max − slack − (F_c + b max|q′|√x), one λ a corner.
struct CornerTerms {
  DriveForces fu, fx, f0;
  DriveVector k;
  DriveForces friction_x_hi, friction_x_lo, friction_hi, friction_lo;
  double peak_dq = 0.0;
};

void add_feed_change_rows(const Machine& machine, Strategy strategy, const CornerTerms& t,
                          double force_limit, const FeedChange& change, double root0,
                          FeedConstraints* out) {
  const bool infinity = strategy == Strategy::min_infinity;
  // The infinity strategy's friction allowance: F_c + b max|q′| √x (√x by its tangent).
  const double friction_root = machine.inertia.viscous_friction * t.peak_dq;
  const double limit =
      infinity ? force_limit - change.slack - machine.inertia.coulomb_friction : force_limit;
  int corner = 0;
  for (const double f2 : {0.0, 1.0})
    for (const double rate : {-change.rate, change.rate}) {
      ++corner;
      for (int i = 0; i < kDrives; ++i) {
        const double lambda = infinity ? t.k(i) : 0.0;
        const double u = f2 * t.fu(i), root = rate * t.fu(i);
        // Upper: F̄ + ḟ f_u √x + friction ≤ F_max; lower: −(F̄ + ḟ f_u √x + friction) ≤ F_max.
        FeedRow upper{u, f2 * t.fx(i), lambda, limit - t.f0(i), FeedLimit::feed_change,
                      i, -1,           corner};
        FeedRow lower{-u, -f2 * t.fx(i), -lambda, limit + t.f0(i), FeedLimit::feed_change, i,
                      -1, corner};
        if (infinity) {
          add_with_root(out, upper, root + friction_root, root0);
          add_with_root(out, lower, -root + friction_root, root0);
        } else {
          upper.x += t.friction_x_hi(i);
          upper.bound -= t.friction_hi(i);
          lower.x -= t.friction_x_lo(i);
          lower.bound += t.friction_lo(i);
          add_with_root(out, upper, root, root0);
          add_with_root(out, lower, -root, root0);
        }
      }
    }
}

}  // namespace

bool feed_constraints(const Machine& machine, Strategy strategy, double preload,
                      const Segment& path, double s, double force_limit, double speed_limit,
                      FeedConstraints* out, const FeedChange& change) {
  return feed_constraints(machine, strategy, preload, derivatives_along(path, s), force_limit,
                          speed_limit, out, change);
}

bool feed_constraints(const Machine& machine, Strategy strategy, double preload,
                      const PathDerivatives& d, double force_limit, double speed_limit,
                      FeedConstraints* out, const FeedChange& change) {
  *out = FeedConstraints{};
  const std::optional<Jacobian> jm = jacobian(machine.geometry, d.pose);
  if (!jm) return false;
  bool singular = false;
  const DriveVector k = null_vector(*jm, &singular);
  if (singular) return false;
  // The wrench W = W_u u + W_x x + W_0 (the plan check's split, plan_check.cpp): inverse
  // dynamics is affine in ẍ and quadratic in ẋ.
  const PoseRate zero = PoseRate::Zero();
  const Wrench w0 = *inverse_dynamics(machine, d.pose, zero, zero);
  const Wrench wu = *inverse_dynamics(machine, d.pose, zero, d.first) - w0;
  const Wrench wx = *inverse_dynamics(machine, d.pose, d.first, d.second) - w0;
  DriveForces fu, fx, f0;
  if (strategy == Strategy::two_arm) {
    fu = ForceDistribution::two_arm(machine.geometry, d.pose, wu, 0.0);
    fx = ForceDistribution::two_arm(machine.geometry, d.pose, wx, 0.0);
    f0 = ForceDistribution::two_arm(machine.geometry, d.pose, w0, preload);
  } else {
    fu = ForceDistribution::min_euclidean(*jm, wu);
    fx = ForceDistribution::min_euclidean(*jm, wx);
    f0 = ForceDistribution::min_euclidean(*jm, w0);
  }
  const DriveVelocities dq = *jm * d.first;  // q′: drive speed per unit ṡ
  const double peak_dq = dq.cwiseAbs().maxCoeff();
  if (!(peak_dq > 0.0)) return false;  // a path that does not move the drives
  out->max_state = speed_limit * speed_limit / (peak_dq * peak_dq);
  const double root = std::sqrt(out->max_state);
  const Inertia& in = machine.inertia;
  CornerTerms corner{fu, fx, f0, k, {}, {}, {}, {}, peak_dq};
  for (int i = 0; i < kDrives; ++i) {
    const double sign = dq(i) > 0.0 ? 1.0 : (dq(i) < 0.0 ? -1.0 : 0.0);
    const double viscous = in.viscous_friction * dq(i);  // β_i: friction b q′_i √x
    // √x ≤ √x₀/2 + x/(2√x₀) (tangent at x₀) and √x ≥ x/√x₀ on [0, x₀] (chord).
    const double tangent_x = viscous / (2.0 * root), tangent_0 = viscous * root / 2.0;
    const double chord_x = viscous / root;
    const bool rises = viscous >= 0.0;
    AffineForce upper{fu(i), fx(i) + (rises ? tangent_x : chord_x),
                      f0(i) + std::max(0.0, sign * in.coulomb_friction) + (rises ? tangent_0 : 0.0),
                      strategy == Strategy::min_infinity ? k(i) : 0.0};
    AffineForce lower{fu(i), fx(i) + (rises ? chord_x : tangent_x),
                      f0(i) + std::min(0.0, sign * in.coulomb_friction) + (rises ? 0.0 : tangent_0),
                      upper.lambda};
    const int drive = i;
    out->add({upper.u, upper.x, upper.lambda, force_limit - upper.constant, FeedLimit::drive_force,
              drive, -1});
    out->add({-lower.u, -lower.x, -lower.lambda, force_limit + lower.constant,
              FeedLimit::drive_force, drive, -1});
    // The plan check's corners take friction at rest or at full feed whatever f: between 0 and
    // F_c sign(q′_i) + β_i √x (√x by its tangent), for the rows of two-arm and Euclidean.
    corner.friction_x_hi(i) = rises ? tangent_x : 0.0;
    corner.friction_hi(i) = std::max(0.0, sign * in.coulomb_friction) + (rises ? tangent_0 : 0.0);
    corner.friction_x_lo(i) = rises ? 0.0 : tangent_x;
    corner.friction_lo(i) = std::min(0.0, sign * in.coulomb_friction) + (rises ? 0.0 : tangent_0);
  }
  if (change.rate > 0.0) {
    const double x0 = change.tangent_state > 0.0 ? change.tangent_state : out->max_state;
    add_feed_change_rows(machine, strategy, corner, force_limit, change, std::sqrt(x0), out);
  }
  int fastest = 0;
  for (int i = 1; i < kDrives; ++i)
    if (std::abs(dq(i)) > std::abs(dq(fastest))) fastest = i;
  out->add({0.0, 1.0, 0.0, out->max_state, FeedLimit::drive_speed, fastest, -1});
  out->add({0.0, -1.0, 0.0, 0.0, FeedLimit::none, -1, -1});
  out->add({1.0, 0.0, 0.0, kAccelerationBound, FeedLimit::none, -1, -1});
  out->add({-1.0, 0.0, 0.0, kAccelerationBound, FeedLimit::none, -1, -1});
  return true;
}

FeedConstraints eliminate_internal_force(const FeedConstraints& rows) {
  FeedConstraints out;
  out.max_state = rows.max_state;
  auto add_scaled = [&](FeedRow r) {
    const double norm = std::hypot(r.u, r.x);
    if (!(norm > 0.0)) return;  // 0 ≤ bound: the pair of one drive's two rows, F_max ≥ 0
    r.u /= norm;
    r.x /= norm;
    r.bound /= norm;
    r.lambda = 0.0;
    out.add(r);
  };
  for (int p = 0; p < rows.count; ++p) {
    const FeedRow& a = rows.rows[static_cast<std::size_t>(p)];
    if (a.lambda == 0.0) {
      add_scaled(a);
      continue;
    }
    if (a.lambda < 0.0) continue;
    for (int n = 0; n < rows.count; ++n) {
      const FeedRow& b = rows.rows[static_cast<std::size_t>(n)];
      if (!(b.lambda < 0.0) || b.corner != a.corner) continue;
      const double wa = -b.lambda, wb = a.lambda;  // both positive
      add_scaled({wa * a.u + wb * b.u, wa * a.x + wb * b.x, 0.0, wa * a.bound + wb * b.bound,
                  a.limit, a.drive, b.drive, a.corner});
    }
  }
  return out;
}

bool feasible_states(const FeedConstraints& rows, double step, const FeedInterval& next,
                     FeedInterval* states) {
  // The rows with the two of the next interval: lo ≤ x + 2Δu ≤ hi.
  std::array<FeedRow, FeedConstraints::kCapacity + 2> all{};
  int count = 0;
  for (int r = 0; r < rows.count; ++r) all[static_cast<std::size_t>(count++)] = rows.rows[r];
  const double norm = std::hypot(2.0 * step, 1.0);
  all[static_cast<std::size_t>(count++)] = {2.0 * step / norm, 1.0 / norm, 0.0, next.hi / norm};
  all[static_cast<std::size_t>(count++)] = {-2.0 * step / norm, -1.0 / norm, 0.0, -next.lo / norm};
  FeedInterval out{-std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::infinity()};
  // c x ≤ d: a bound on x, or (c = 0) a condition that holds or not.
  auto bound = [&out](double c, double d, double tol) {
    if (std::abs(c) < 1e-12) {
      if (d < -tol) out = {1.0, 0.0};
    } else if (c > 0.0) {
      out.hi = std::min(out.hi, d / c);
    } else {
      out.lo = std::max(out.lo, d / c);
    }
  };
  for (int p = 0; p < count; ++p) {
    const FeedRow& a = all[static_cast<std::size_t>(p)];
    if (a.u == 0.0) {
      bound(a.x, a.bound, tolerance(a));
      continue;
    }
    if (a.u < 0.0) continue;
    for (int n = 0; n < count; ++n) {
      const FeedRow& b = all[static_cast<std::size_t>(n)];
      if (!(b.u < 0.0)) continue;
      const double wa = -b.u, wb = a.u;  // both positive: the sum has no u
      bound(wa * a.x + wb * b.x, wa * a.bound + wb * b.bound,
            wa * tolerance(a) + wb * tolerance(b));
    }
  }
  // x ≥ 0 and the speed limit are rows, so a non-empty result is bounded.
  *states = out;
  return out.lo <= out.hi + 1e-9 * (1.0 + std::abs(out.hi));
}

FeedInterval acceleration_range(const FeedConstraints& rows, double x, int* upper_row) {
  FeedInterval out{-std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::infinity()};
  for (int r = 0; r < rows.count; ++r) {
    const FeedRow& row = rows.rows[static_cast<std::size_t>(r)];
    const double rest = row.bound - row.x * x;  // row.u · u ≤ rest
    if (row.u == 0.0) {
      if (rest < -tolerance(row)) out = {1.0, 0.0};  // x itself is not admissible
      continue;
    }
    const double limit = rest / row.u;
    if (row.u > 0.0 && limit < out.hi) {
      out.hi = limit;
      if (upper_row != nullptr) *upper_row = r;
    } else if (row.u < 0.0) {
      out.lo = std::max(out.lo, limit);
    }
  }
  return out;
}

}  // namespace archi
