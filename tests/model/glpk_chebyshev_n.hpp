#pragma once
// The minimum infinity norm for M drives and D degrees of freedom as a linear program solved
// by GLPK: the reference of the multi-dimensional null-space tests and the peer of their
// benchmark (GlpkChebyshev is its four-drive case). It knows nothing of the null space:
//
//   minimise t  over F ∈ R^M (free), t (free)
//   subject to  J_mᵀ F = F_nac,   −t ≤ F_i ≤ t   (i = 1..M)
#include <glpk.h>

#include <optional>
#include <vector>

#include <Eigen/Core>

namespace archi::test {

class GlpkChebyshevN {
 public:
  struct Solution {
    double peak = 0.0;  ///< min ‖F‖∞ (N)
    Eigen::VectorXd forces;
  };

  GlpkChebyshevN(int drives, int dof) : m_(drives), dof_(dof), lp_(glp_create_prob()) {
    glp_term_out(GLP_OFF);
    glp_set_obj_dir(lp_, GLP_MIN);
    glp_add_cols(lp_, m_ + 1);  // columns 1..M: F, column M + 1: t
    for (int col = 1; col <= m_ + 1; ++col) glp_set_col_bnds(lp_, col, GLP_FR, 0.0, 0.0);
    glp_set_obj_coef(lp_, m_ + 1, 1.0);
    glp_add_rows(lp_, dof_ + 2 * m_);  // rows 1..D: J_mᵀ F = F_nac; then the bounds
    for (int i = 0; i < m_; ++i) {
      int index[3] = {0, i + 1, m_ + 1};
      double below[3] = {0.0, 1.0, -1.0};  // F_i − t ≤ 0
      double above[3] = {0.0, 1.0, 1.0};   // F_i + t ≥ 0
      glp_set_mat_row(lp_, dof_ + 1 + 2 * i, 2, index, below);
      glp_set_row_bnds(lp_, dof_ + 1 + 2 * i, GLP_UP, 0.0, 0.0);
      glp_set_mat_row(lp_, dof_ + 2 + 2 * i, 2, index, above);
      glp_set_row_bnds(lp_, dof_ + 2 + 2 * i, GLP_LO, 0.0, 0.0);
    }
    glp_init_smcp(&options_);
    options_.msg_lev = GLP_MSG_OFF;
    options_.presolve = GLP_ON;
    // GLPK's default tolerances (1e-7) once accepted, in 10,000 random cases, a vertex 1.1e-6
    // above the optimum (an entry of J_m was 3e-7); these make it exact to ~1e-12 at no cost.
    options_.tol_bnd = 1e-10;
    options_.tol_dj = 1e-10;
    index_.resize(static_cast<std::size_t>(m_) + 1);
    value_.resize(static_cast<std::size_t>(m_) + 1);
  }
  ~GlpkChebyshevN() { glp_delete_prob(lp_); }
  GlpkChebyshevN(const GlpkChebyshevN&) = delete;
  GlpkChebyshevN& operator=(const GlpkChebyshevN&) = delete;

  /// The optimum for J_m (M × D) and F_nac (D), or nothing if GLPK does not find one.
  std::optional<Solution> solve(const Eigen::MatrixXd& jm, const Eigen::VectorXd& wrench) {
    for (int c = 0; c < dof_; ++c) {
      for (int i = 0; i < m_; ++i) {
        index_[static_cast<std::size_t>(i) + 1] = i + 1;
        value_[static_cast<std::size_t>(i) + 1] = jm(i, c);
      }
      glp_set_mat_row(lp_, c + 1, m_, index_.data(), value_.data());
      glp_set_row_bnds(lp_, c + 1, GLP_FX, wrench(c), wrench(c));
    }
    if (glp_simplex(lp_, &options_) != 0 || glp_get_status(lp_) != GLP_OPT) return std::nullopt;
    Solution out;
    out.peak = glp_get_obj_val(lp_);
    out.forces.resize(m_);
    for (int i = 0; i < m_; ++i) out.forces(i) = glp_get_col_prim(lp_, i + 1);
    return out;
  }

 private:
  int m_, dof_;
  glp_prob* lp_;
  glp_smcp options_{};
  std::vector<int> index_;
  std::vector<double> value_;
};

}  // namespace archi::test
