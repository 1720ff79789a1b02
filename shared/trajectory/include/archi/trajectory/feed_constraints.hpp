#pragma once
// The drive limits at one point of a path as linear constraints on the feed (TOPP-RA, Pham &
// Pham, IEEE T-RO 34(3) 2018, eq. 4–6): with the state x = ṡ² and the control u = s̈, the
// nacelle moves as ẋ = x′ ṡ, ẍ = x′ u + x″ ṡ² (sample.hpp: derivatives_along), so its wrench
// (dynamics.hpp) and every drive force of a strategy are affine in (u, x):
//
//   F_i = a_i u + b_i x + c_i + friction_i(ṡ) + λ k_i,       |F_i| ≤ F_max,
//   |q′_i| ṡ ≤ v_max  ⇔  x ≤ v_max² / max_i q′_i²,           q′ = J_m x′,
//
// F̄ = a u + b x + c the minimum-Euclidean solution (paper eq. 10) and k the null vector under
// the minimum infinity norm, where λ is free (docs/time-optimal-feed.md); two-arm (paper eq. 9,
// linear in the wrench plus the preload's constant) and Euclidean fix λ, so their rows have
// no λ. Friction as the controller feeds it forward (F_c tanh(q̇/ε) + b q̇): its Coulomb part
// is bounded by 0 and F_c sign(q′_i) (ṡ ≥ 0 fixes the sign), its viscous part b q′_i √x by
// the tangent and the chord of √x at the speed limit's x (both conservative).
//
// Every feed change the core may make at any point (pause, resume, override, controlled stop:
// f² ∈ {0, 1}, ḟ = ±r, plan_check.hpp) adds its own corner, with its own λ: the acceleration
// there is x′(f²u + ḟṡ) + x″f²x, so a force row gains a term in √x = ṡ, bounded by the tangent
// of √x at a chosen x₀ where it raises the force and by its chord up to the speed limit where it
// lowers it (both safe; the tangent exact at x₀). Not real-time, but nothing allocates: a planner
// calls this at every grid point.
#include <array>
#include <cstdint>

#include "archi/distribution/force_distribution.hpp"
#include "archi/model/machine.hpp"
#include "archi/trajectory/sample.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi {

/// What a constraint row stands for (for a display of what limits the feed).
enum class FeedLimit : std::uint8_t {
  none = 0,
  drive_force = 1,  ///< one drive's force, or (minimum infinity norm) two drives' together
  drive_speed = 2,
  feed_change = 3,      ///< a drive's force if the feed changed here (pause, override, stop ramp)
  programmed_feed = 4,  ///< the program's F (or the rapid speed), never exceeded
};

/// One linear constraint g_u u + g_x x + g_λ λ ≤ h, and what it comes from.
struct FeedRow {
  double u = 0.0, x = 0.0, lambda = 0.0, bound = 0.0;
  FeedLimit limit = FeedLimit::none;
  int drive = -1;  ///< 0-based; −1 for the bounds of x and u
  int other = -1;  ///< the second drive of a row where λ was eliminated
  int corner = 0;  ///< whose λ: 0 the programmed feed, 1–4 a feed change's corner
};

/// The feed changes the plan check covers at every point (plan_check.hpp): f² ∈ {0, 1} and
/// ḟ = ±rate, the forces of the minimum infinity norm bounded as it bounds them (the optimum
/// plus the continuity slack plus the largest friction).
struct FeedChange {
  double rate = 0.0;           ///< |ḟ| (1/s), 1 / feed_ramp_time; 0: no feed-change rows
  double slack = 0.0;          ///< N: the continuity slack of the infinity strategy's λ
  double tangent_state = 0.0;  ///< x₀ of √x's tangent (1/s²); 0: the speed limit's x
};

/// The constraints of one grid point, fixed capacity.
struct FeedConstraints {
  static constexpr int kCapacity = 96;
  std::array<FeedRow, kCapacity> rows{};
  int count = 0;
  double max_state = 0.0;  ///< x ≤ this from the drive speeds (1/s²)
  void add(const FeedRow& row) { rows[static_cast<std::size_t>(count++)] = row; }
};

/// The rows at the fraction `s` of `path` in (u, x, λ): two force rows per drive, and as many
/// for each corner of `change`, x below the speed limit and x ≥ 0, |u| below a bound far above
/// any real acceleration (so that the polytope is bounded). `force_limit` and `speed_limit`
/// (N, m/s) are the planner's, at most the machine's. Returns false where an arm cannot reach
/// the path or J_m is singular.
bool feed_constraints(const Machine& machine, Strategy strategy, double preload,
                      const Segment& path, double s, double force_limit, double speed_limit,
                      FeedConstraints* out, const FeedChange& change = {});

/// The same at a point given by the path's pose and derivatives there (sample.hpp), for a path
/// of several segments parameterised as one.
bool feed_constraints(const Machine& machine, Strategy strategy, double preload,
                      const PathDerivatives& at, double force_limit, double speed_limit,
                      FeedConstraints* out, const FeedChange& change = {});

/// Fourier–Motzkin elimination of λ, corner by corner: for every pair of rows of one corner
/// whose λ coefficients have opposite signs (g_p λ ≤ …, g_n λ ≤ … with g_p > 0 > g_n),
/// −g_n·(row p) + g_p·(row n) has no λ; rows without λ stay. "Some λ per corner satisfies all
/// rows" ⇔ the result holds: at most 16 rows per corner for its eight force rows, plus 4.
/// Rows are scaled to unit length in (u, x).
FeedConstraints eliminate_internal_force(const FeedConstraints& rows);

/// An interval of x or u; empty when lo > hi.
struct FeedInterval {
  double lo = 0.0, hi = 0.0;
  bool empty() const { return lo > hi; }
};

/// The two 2-variable LPs of TOPP-RA's backward pass (eq. 12, Δ = `step`): the least and the
/// largest x for which some u satisfies `rows` (λ eliminated) and `next.lo` ≤ x + 2Δu ≤
/// `next.hi`, solved exactly by projecting the polygon on x (Fourier–Motzkin on u: every pair
/// of rows with opposite u coefficients). False when it is empty.
bool feasible_states(const FeedConstraints& rows, double step, const FeedInterval& next,
                     FeedInterval* states);

/// The admissible u at the state x (a 1-variable LP), and the row that bounds it above.
FeedInterval acceleration_range(const FeedConstraints& rows, double x, int* upper_row = nullptr);

}  // namespace archi
