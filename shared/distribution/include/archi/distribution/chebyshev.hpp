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
// R ≥ 2: the optimum is the largest h over the references, the sets of R + 1 drives whose rows
// of N have rank R (de la Vallée Poussin), found by enumerating them from N's minors; its
// vertex, where R + 1 of the constraints |f_i + n_i λ| ≤ t are active, is checked against
// every drive. Where that check fails (ties between references, vanishing minors: degenerate
// vertices), the primal simplex on the problem's dual,
//
//   max yᵀf  subject to  Nᵀy = 0,  ‖y‖₁ ≤ 1        (y = p − q, p, q ≥ 0, plus a slack),
//
// goes on from that reference's basis (Dantzig's rule, Bland's after a few pivots so that a
// degenerate vertex cannot cycle); the optimal basis's simplex multipliers are (−λ, t).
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
  int pivots = 0;      ///< simplex pivots after the best reference (R ≥ 2; 0 but when degenerate)
};

/// ‖f + N λ‖∞.
template <int M, int R>
double infinity_norm(const Eigen::Matrix<double, M, 1>& f, const Eigen::Matrix<double, M, R>& n,
                     const NullCoordinates<R>& lambda) {
  return (f + n * lambda).cwiseAbs().maxCoeff();
}

/// The references of the min-max: every K of M drives in lexicographic order.
template <int M, int K>
struct References {
  static constexpr int binomial(int n, int k) {
    return k == 0 ? 1 : binomial(n - 1, k - 1) * n / k;
  }
  static constexpr int count = binomial(M, K);
  int drives[count][K] = {};
  constexpr References() {
    int s[K] = {};
    for (int k = 0; k < K; ++k) s[k] = k;
    for (int r = 0; r < count; ++r) {
      for (int k = 0; k < K; ++k) drives[r][k] = s[k];
      int k = K - 1;  // the next combination
      while (k >= 0 && s[k] == M - K + k) --k;
      if (k < 0) break;
      ++s[k];
      for (int j = k + 1; j < K; ++j) s[j] = s[j - 1] + 1;
    }
  }
};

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
    constexpr int kSlack = -1;  // the slack's place in `drive`
    using Square = Eigen::Matrix<double, kRows, kRows>;
    using Vec = Eigen::Matrix<double, kRows, 1>;
    using Forces = Eigen::Matrix<double, M, 1>;
    const double scale = 1.0 + f.cwiseAbs().maxCoeff();
    const double n_scale = n.cwiseAbs().maxCoeff();
    if (!(n_scale > 0.0)) return out;

    // The basis: R + 1 columns, each a drive i with a sign s (the column (s n_i; 1), cost
    // s f_i: y_i = s·weight) or the slack (the column (0; 1), cost 0).
    int drive[kRows];
    double sign[kRows];
    auto column = [&](int k) {
      Vec a = Vec::Unit(R);
      if (drive[k] != kSlack) a.template head<R>() = sign[k] * n.row(drive[k]).transpose();
      return a;
    };

    // First basis: the best reference. A reference is R + 1 drives S whose rows of N have
    // rank R; their dependency c (c_k = (−1)^k · the minor of N's rows S without k, so that
    // Σ c_k n_k = 0) is unique up to scale, and the least max over S of |f_k + n_k λ| is
    // h(S) = |Σ c_k f_k| / Σ|c_k|, reached with f_k + n_k λ = σ_k h, σ_k = sign(c_k Σ c f).
    // Every vertex of the dual is such a reference with y = σ|c| / Σ|c| (or y = 0), so the
    // optimum is the largest h(S) (de la Vallée Poussin). The enumeration, C(M, R + 1)
    // references, finds it; its vertex is then checked against every drive, and where the
    // largest h is reached by several references or some c_k vanish (degenerate vertices)
    // and the check fails, the simplex walks from there to the vertex whose λ satisfies
    // every drive.
    //
    // The minors of N's rows: 2 × 2 on columns 0 and 1 for every pair i < j, and for R = 3
    // the 3 × 3 of every triple i < j < k by Laplace along column 2. Only those are read.
    static_assert(R <= 3, "references of up to 4 drives");
    constexpr int kTriples = R == 3 ? M : 1;
    double pair[M][M];
    double triple[kTriples][kTriples][kTriples];
    for (int i = 0; i < M; ++i)
      for (int j = i + 1; j < M; ++j) pair[i][j] = n(i, 0) * n(j, 1) - n(i, 1) * n(j, 0);
    if constexpr (R == 3)
      for (int i = 0; i < M; ++i)
        for (int j = i + 1; j < M; ++j)
          for (int k = j + 1; k < M; ++k)
            triple[i][j][k] = n(i, 2) * pair[j][k] - n(j, 2) * pair[i][k] + n(k, 2) * pair[i][j];
    // The dependency of the reference s: c_k = (−1)^k · the minor of s without s_k.
    auto dependency = [&](const int(&s)[kRows]) {
      if constexpr (R == 2) {
        return Vec(pair[s[1]][s[2]], -pair[s[0]][s[2]], pair[s[0]][s[1]]);
      } else {
        return Vec(triple[s[1]][s[2]][s[3]], -triple[s[0]][s[2]][s[3]], triple[s[0]][s[1]][s[3]],
                   -triple[s[0]][s[1]][s[2]]);
      }
    };
    auto level_of = [&](const int(&s)[kRows], const Vec& c) {  // Σ c_k f_k
      double level = 0.0;
      for (int k = 0; k < kRows; ++k) level += c(k) * f(s[k]);
      return level;
    };
    // Every reference, its h = |Σ c f| / Σ|c| (−1 where the rows have rank below R, c = 0:
    // no vertex), then the largest: two branch-free passes, the choice being unpredictable.
    constexpr References<M, kRows> kReferences{};
    const double rank_floor = 1e-12 * (R == 2 ? n_scale * n_scale : n_scale * n_scale * n_scale);
    Eigen::Array<double, kReferences.count, 1> h;
    for (int r = 0; r < kReferences.count; ++r) {
      const int(&s)[kRows] = kReferences.drives[r];
      const Vec c = dependency(s);
      const double weight = c.cwiseAbs().sum();
      h(r) = weight > rank_floor ? std::abs(level_of(s, c)) / weight : -1.0;
    }
    int best = 0;
    const double best_h = h.maxCoeff(&best);
    for (int k = 0; k < kRows; ++k) drive[k] = kReferences.drives[best][k];
    if (best_h < 0.0) return out;  // N of rank below R
    const double tolerance = 1e-13 * scale;
    {
      // The reference's vertex, f_k + n_k λ = σ_k h, from R of its drives: all but the one
      // whose minor |c_k| is the largest (the best-conditioned R × R system, |det| = |c_k|).
      const Vec c = dependency(drive);
      const bool negative = level_of(drive, c) < 0.0;
      for (int k = 0; k < kRows; ++k) sign[k] = (c(k) < 0.0) != negative ? -1.0 : 1.0;
      int left_out = 0;
      c.cwiseAbs().maxCoeff(&left_out);
      Eigen::Matrix<double, R, R> rows;
      NullCoordinates<R> rhs;
      for (int k = 0, row = 0; k < kRows; ++k) {
        if (k == left_out) continue;
        rows.row(row) = n.row(drive[k]);
        rhs(row++) = sign[k] * best_h - f(drive[k]);
      }
      const NullCoordinates<R> lambda = rows.inverse() * rhs;
      const double value = infinity_norm<M, R>(f, n, lambda);
      if (value <= best_h + tolerance) {  // every drive within h: optimal, the common case
        out.lambda = lambda;
        out.value = value;
        out.ok = std::isfinite(value);
        return out;
      }
    }
    // Otherwise the simplex from this basis.
    bool in_basis[M] = {};
    for (int k = 0; k < kRows; ++k) in_basis[drive[k]] = true;
    Square bm;
    for (int k = 0; k < kRows; ++k) bm.col(k) = column(k);
    Square inverse = bm.inverse();
    bool slack_in_basis = false;
    Vec cb;
    constexpr int kMaxPivots = 16 * (M + 1);  // far above what a vertex walk here takes
    for (int pivot = 0; pivot < kMaxPivots; ++pivot) {
      for (int k = 0; k < kRows; ++k) cb(k) = drive[k] == kSlack ? 0.0 : sign[k] * f(drive[k]);
      // The simplex multipliers π = (−λ, t): the primal point of this basis. The gain of
      // drive i with sign s is s (f_i + n_i λ) − t, of the slack −t.
      const Vec pi = inverse.transpose() * cb;
      const NullCoordinates<R> lambda = -pi.template head<R>();
      const double t = pi(R);
      const Forces residual = f + n * lambda;
      // Entering column: the largest gain, the most violated |f_i + n_i λ| ≤ t; or, once
      // many pivots have passed without an end, the first positive one in the order
      // (0, +), (0, −), (1, +), …, slack (Bland's rule: degenerate vertices cannot cycle).
      const bool bland = pivot >= 4 * (M + 1);
      int entering = kSlack;
      double entering_sign = 1.0;
      double best_gain = slack_in_basis ? -std::numeric_limits<double>::infinity() : -t;
      if (bland) {
        for (int i = 0; i < M; ++i) {
          if (in_basis[i]) continue;
          if (residual(i) - t > tolerance || -residual(i) - t > tolerance) {
            entering = i;
            entering_sign = residual(i) - t > tolerance ? 1.0 : -1.0;
            best_gain = std::numeric_limits<double>::infinity();
            break;
          }
        }
      } else {
        for (int i = 0; i < M; ++i) {
          if (in_basis[i] || !(std::abs(residual(i)) - t > best_gain)) continue;
          best_gain = std::abs(residual(i)) - t;
          entering = i;
          entering_sign = residual(i) < 0.0 ? -1.0 : 1.0;
        }
      }
      if (!(best_gain > tolerance)) {
        // Optimal: |f_i + n_i λ| ≤ t for every i.
        out.lambda = lambda;
        out.value = residual.cwiseAbs().maxCoeff();
        out.ok = std::isfinite(out.value);
        out.pivots = pivot;
        return out;
      }
      Vec a = Vec::Unit(R);
      if (entering != kSlack) a.template head<R>() = entering_sign * n.row(entering).transpose();
      const Vec w = inverse * a;
      const Vec x = inverse.col(R);  // y on the basis: Nᵀy = 0, Σ|y| + slack = 1
      // Leaving column: the ratio test, ties to the lowest in the order above.
      auto order = [&](int k) {
        return drive[k] == kSlack ? 2 * M : 2 * drive[k] + (sign[k] < 0.0);
      };
      int leaving = -1;
      double ratio = std::numeric_limits<double>::infinity();
      for (int k = 0; k < kRows; ++k) {
        if (w(k) <= 1e-12) continue;
        const double q = std::max(x(k), 0.0) / w(k);
        if (q < ratio - 1e-15 ||
            (q <= ratio + 1e-15 && leaving >= 0 && order(k) < order(leaving))) {
          ratio = q;
          leaving = k;
        }
      }
      if (leaving < 0) return out;  // unbounded: cannot happen with ‖y‖₁ ≤ 1
      if (drive[leaving] == kSlack)
        slack_in_basis = false;
      else
        in_basis[drive[leaving]] = false;
      if (entering == kSlack)
        slack_in_basis = true;
      else
        in_basis[entering] = true;
      drive[leaving] = entering;
      sign[leaving] = entering_sign;
      // The new inverse by one elimination step on the pivot row (product form), refreshed
      // from scratch every few pivots against rounding.
      if (pivot % 8 == 7) {
        for (int k = 0; k < kRows; ++k) bm.col(k) = column(k);
        inverse = bm.inverse();
      } else {
        const Eigen::Matrix<double, 1, kRows> row = inverse.row(leaving) / w(leaving);
        inverse.noalias() -= w * row;
        inverse.row(leaving) = row;
      }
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
