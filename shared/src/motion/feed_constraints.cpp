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

bool admits(const FeedRow& r, double u, double x) {
  return r.u * u + r.x * x <= r.bound + tolerance(r);
}

}  // namespace

bool feed_constraints(const Machine& machine, Strategy strategy, double preload,
                      const Segment& path, double s, double force_limit, double speed_limit,
                      FeedConstraints* out) {
  *out = FeedConstraints{};
  const PathDerivatives d = derivatives_along(path, s);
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
      if (!(b.lambda < 0.0)) continue;
      const double wa = -b.lambda, wb = a.lambda;  // both positive
      add_scaled({wa * a.u + wb * b.u, wa * a.x + wb * b.x, 0.0, wa * a.bound + wb * b.bound,
                  FeedLimit::drive_force, a.drive, b.drive});
    }
  }
  return out;
}

bool solve_feed_lp(const FeedConstraints& rows, double step, const FeedInterval& next,
                   const Eigen::Vector2d& objective, Eigen::Vector2d* best) {
  // The rows with the two of the next interval: lo ≤ x + 2Δu ≤ hi.
  std::array<FeedRow, FeedConstraints::kCapacity + 2> all{};
  int count = 0;
  for (int r = 0; r < rows.count; ++r) all[static_cast<std::size_t>(count++)] = rows.rows[r];
  const double norm = std::hypot(2.0 * step, 1.0);
  all[static_cast<std::size_t>(count++)] = {2.0 * step / norm, 1.0 / norm, 0.0, next.hi / norm};
  all[static_cast<std::size_t>(count++)] = {-2.0 * step / norm, -1.0 / norm, 0.0, -next.lo / norm};
  double value = -std::numeric_limits<double>::infinity();
  bool found = false;
  for (int i = 0; i < count; ++i)
    for (int j = i + 1; j < count; ++j) {
      const FeedRow &a = all[static_cast<std::size_t>(i)], &b = all[static_cast<std::size_t>(j)];
      const double det = a.u * b.x - a.x * b.u;
      if (std::abs(det) < 1e-12) continue;  // parallel: no vertex
      const double u = (a.bound * b.x - a.x * b.bound) / det;
      const double x = (a.u * b.bound - a.bound * b.u) / det;
      const double v = objective.x() * u + objective.y() * x;
      if (v <= value) continue;
      bool inside = true;
      for (int r = 0; r < count && inside; ++r)
        inside = admits(all[static_cast<std::size_t>(r)], u, x);
      if (!inside) continue;
      value = v;
      *best = Eigen::Vector2d(u, x);
      found = true;
    }
  return found;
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
