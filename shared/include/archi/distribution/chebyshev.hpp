#pragma once
// The minimum infinity norm over a null space of dimension R (paper III.3: "may be extended
// to the case of a multi-dimensional null-space"): the discrete Chebyshev problem
//
//   min over λ ∈ R^R of ‖f + N λ‖∞,   f ∈ R^M, N ∈ R^{M×R} of rank R,
//
// exact, for the small sizes of a redundant machine (M drives, R = M − DOF ≤ 3). Fixed sizes
// as template parameters: nothing allocates; every function is real-time safe.
//
// R = 1 is the paper's: the optimum is a crossing of two of the lines ±(f_i + λ n_i).
// R ≥ 2 solves the problem's dual,
//
//   max yᵀf  subject to  Nᵀy = 0,  ‖y‖₁ ≤ 1        (y = p − q, p, q ≥ 0, plus a slack),
//
// with the primal simplex on R + 1 equality rows (Dantzig's rule, Bland's after a few pivots so
// that a degenerate vertex cannot cycle). The optimal basis's simplex multipliers are (−λ, t):
// the primal optimum, the vertex where R + 1 of the constraints |f_i + n_i λ| ≤ t are active.
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/LU>

namespace archi {

template <int R>
using NullCoordinates = Eigen::Matrix<double, R, 1>;

template <int R>
struct ChebyshevSolution {
  NullCoordinates<R> lambda = NullCoordinates<R>::Zero();
  double value = 0.0;  ///< ‖f + N λ‖∞ at `lambda`
  bool ok = false;     ///< false: N not of rank R or the input not finite
};

/// ‖f + N λ‖∞.
template <int M, int R>
double infinity_norm(const Eigen::Matrix<double, M, 1>& f, const Eigen::Matrix<double, M, R>& n,
                     const NullCoordinates<R>& lambda) {
  return (f + n * lambda).cwiseAbs().maxCoeff();
}

/// The exact minimum of ‖f + N λ‖∞ over λ. Real-time safe.
template <int M, int R>
ChebyshevSolution<R> min_infinity_norm(const Eigen::Matrix<double, M, 1>& f,
                                       const Eigen::Matrix<double, M, R>& n) {
  static_assert(R >= 1 && R < M, "a null space of 1 to M − 1 dimensions");
  ChebyshevSolution<R> out;
  if (!f.allFinite() || !n.allFinite()) return out;
  if constexpr (R == 1) {
    // The crossings λ = −(f_i ∓ f_j)/(n_i ∓ n_j): M(M − 1) candidates.
    double best = std::numeric_limits<double>::infinity(), lambda = 0.0;
    for (int i = 0; i < M; ++i)
      for (int j = i + 1; j < M; ++j)
        for (const double sign : {-1.0, 1.0}) {
          const double den = n(i) + sign * n(j);
          if (den == 0.0) continue;
          const double l = -(f(i) + sign * f(j)) / den;
          const double v = (f + l * n).cwiseAbs().maxCoeff();
          if (v < best) {
            best = v;
            lambda = l;
          }
        }
    if (!std::isfinite(best)) return out;  // n = 0: no null space
    out.lambda(0) = lambda;
    out.value = best;
    out.ok = true;
    return out;
  } else {
    constexpr int kRows = R + 1;
    constexpr int kColumns = 2 * M + 1;  // p_0..p_{M−1}, q_0..q_{M−1}, the slack
    using Square = Eigen::Matrix<double, kRows, kRows>;
    using Vec = Eigen::Matrix<double, kRows, 1>;
    const double scale = 1.0 + f.cwiseAbs().maxCoeff();
    const double n_scale = n.cwiseAbs().maxCoeff();
    if (!(n_scale > 0.0)) return out;
    // The columns of the standard form once: p_j = (n_j; 1), q_j = (−n_j; 1), slack (0; 1).
    Eigen::Matrix<double, kRows, kColumns> a;
    Eigen::Matrix<double, kColumns, 1> cost;
    for (int j = 0; j < M; ++j) {
      a.template block<R, 1>(0, j) = n.row(j).transpose();
      a.template block<R, 1>(0, M + j) = -n.row(j).transpose();
      cost(j) = f(j);
      cost(M + j) = -f(j);
    }
    a.template block<R, 1>(0, 2 * M).setZero();
    a.row(R).setOnes();
    cost(2 * M) = 0.0;

    // First basis: R rows of N that are independent (greedy, by elimination), and the slack.
    // Its vertex is y = 0, slack 1: feasible, degenerate.
    int basis[kRows];
    bool in_basis[kColumns] = {};
    {
      Eigen::Matrix<double, R, R> chosen;
      int count = 0;
      Eigen::Matrix<double, R, 1> residual;
      for (int i = 0; i < M && count < R; ++i) {
        residual = n.row(i).transpose();
        for (int c = 0; c < count; ++c) residual -= chosen.col(c).dot(residual) * chosen.col(c);
        const double norm = residual.norm();
        if (norm > 1e-9 * n_scale) {
          chosen.col(count) = residual / norm;
          basis[count++] = i;
        }
      }
      if (count < R) return out;  // N of rank below R
      basis[R] = 2 * M;
      for (int r = 0; r < kRows; ++r) in_basis[basis[r]] = true;
    }
    Square bm;
    for (int r = 0; r < kRows; ++r) bm.col(r) = a.col(basis[r]);
    Square inverse = bm.inverse();
    Vec x = inverse * Vec::Unit(R);  // Nᵀy = 0, Σ(p + q) + slack = 1
    Vec cb, w;
    constexpr int kMaxPivots = 8 * kColumns;  // far above what a vertex walk here takes
    const double tolerance = 1e-13 * scale;
    for (int pivot = 0; pivot < kMaxPivots; ++pivot) {
      for (int r = 0; r < kRows; ++r) cb(r) = cost(basis[r]);
      const Vec pi = inverse.transpose() * cb;
      const Eigen::Matrix<double, kColumns, 1> gains = cost - a.transpose() * pi;
      // Entering column: the largest reduced cost, or the first positive one (Bland) once a
      // few pivots have passed without an end.
      const bool bland = pivot >= 2 * kColumns;
      int entering = -1;
      double best_gain = tolerance;
      for (int j = 0; j < kColumns; ++j) {
        if (in_basis[j] || !(gains(j) > best_gain)) continue;
        best_gain = gains(j);
        entering = j;
        if (bland) break;
      }
      if (entering < 0) {
        // Optimal: π = (μ, t) with |f_i − n_i·μ| ≤ t for every i.
        out.lambda = -pi.template head<R>();
        out.value = infinity_norm<M, R>(f, n, out.lambda);
        out.ok = std::isfinite(out.value);
        return out;
      }
      w = inverse * a.col(entering);
      int leaving = -1;
      double ratio = std::numeric_limits<double>::infinity();
      for (int r = 0; r < kRows; ++r) {
        if (w(r) <= 1e-12) continue;
        const double q = std::max(x(r), 0.0) / w(r);
        if (q < ratio - 1e-15 ||
            (q <= ratio + 1e-15 && leaving >= 0 && basis[r] < basis[leaving])) {
          ratio = q;
          leaving = r;
        }
      }
      if (leaving < 0) return out;  // unbounded: cannot happen with ‖y‖₁ ≤ 1
      in_basis[basis[leaving]] = false;
      in_basis[entering] = true;
      basis[leaving] = entering;
      // The new inverse by one elimination step on the pivot row (product form), refreshed
      // from scratch every few pivots against rounding.
      if (pivot % 8 == 7) {
        for (int r = 0; r < kRows; ++r) bm.col(r) = a.col(basis[r]);
        inverse = bm.inverse();
      } else {
        const Eigen::Matrix<double, 1, kRows> row = inverse.row(leaving) / w(leaving);
        for (int r = 0; r < kRows; ++r)
          if (r != leaving) inverse.row(r) -= w(r) * row;
        inverse.row(leaving) = row;
      }
      x = inverse * Vec::Unit(R);
    }
    return out;  // no end within kMaxPivots: reported, never a wrong answer
  }
}

/// The continuity rule's step in R dimensions (docs/model.md, "Continuity"): from `from`
/// toward `optimum` (where ‖f + N λ‖∞ is at most `level`), the first λ on the segment with
/// ‖f + N λ‖∞ ≤ level; `from` itself when it is already there. In one dimension this is the
/// point of the level interval nearest `from`. Real-time safe.
template <int M, int R>
NullCoordinates<R> toward_level(const Eigen::Matrix<double, M, 1>& f,
                                const Eigen::Matrix<double, M, R>& n,
                                const NullCoordinates<R>& from, const NullCoordinates<R>& optimum,
                                double level) {
  level += 1e-12 * (1.0 + level);  // rounding: the optimum itself is always admitted
  const NullCoordinates<R> d = optimum - from;
  double s = 0.0;  // smallest s ∈ [0, 1] with |a_i + s b_i| ≤ level for every i
  for (int i = 0; i < M; ++i) {
    const double a = f(i) + n.row(i).dot(from), b = n.row(i).dot(d);
    if (std::abs(a) <= level) continue;  // admitted at s = 0, so on all of [0, s] by convexity
    if (b == 0.0) return optimum;        // rounding at the level's edge
    const double lo = std::min((-level - a) / b, (level - a) / b);
    s = std::max(s, lo);
  }
  return from + std::min(s, 1.0) * d;
}

}  // namespace archi
