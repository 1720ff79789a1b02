#pragma once
// The minimum infinity norm force distribution as a linear program solved by GLPK: the
// independent reference of the tests and the peer of the benchmark. It knows nothing of the
// null vector:
//
//   minimise t  over F_d ∈ R⁴ (free), t (free)
//   subject to  J_mᵀ F_d = F_nac,   −t ≤ F_di ≤ t   (i = 1..4)
#include <glpk.h>

#include <optional>

#include "archi/model/pose.hpp"

namespace archi::test {

class GlpkChebyshev {
 public:
  struct Solution {
    double peak = 0.0;  ///< t at the optimum: min ‖F_d‖∞ (N)
    DriveForces forces = DriveForces::Zero();
  };

  GlpkChebyshev() : lp_(glp_create_prob()) {
    glp_term_out(GLP_OFF);
    glp_set_obj_dir(lp_, GLP_MIN);
    glp_add_cols(lp_, kDrives + 1);  // columns 1..4: F_d, column 5: t
    for (int col = 1; col <= kDrives + 1; ++col) glp_set_col_bnds(lp_, col, GLP_FR, 0.0, 0.0);
    glp_set_obj_coef(lp_, kT, 1.0);
    glp_add_rows(lp_, kDof + 2 * kDrives);  // rows 1..3: J_mᵀ F_d = F_nac; then the bounds
    for (int i = 0; i < kDrives; ++i) {
      int index[3] = {0, i + 1, kT};
      double below[3] = {0.0, 1.0, -1.0};  // F_di − t ≤ 0
      double above[3] = {0.0, 1.0, 1.0};   // F_di + t ≥ 0
      glp_set_mat_row(lp_, kDof + 1 + 2 * i, 2, index, below);
      glp_set_row_bnds(lp_, kDof + 1 + 2 * i, GLP_UP, 0.0, 0.0);
      glp_set_mat_row(lp_, kDof + 2 + 2 * i, 2, index, above);
      glp_set_row_bnds(lp_, kDof + 2 + 2 * i, GLP_LO, 0.0, 0.0);
    }
    glp_init_smcp(&options_);
    options_.msg_lev = GLP_MSG_OFF;
    options_.presolve = GLP_ON;
    // GLPK's default tolerances (1e-7) once accepted, in 10,000 random cases, a vertex 1.1e-6
    // above the optimum (an entry of J_m was 3e-7); these make it exact to ~1e-12 at no cost.
    options_.tol_bnd = 1e-10;
    options_.tol_dj = 1e-10;
  }
  ~GlpkChebyshev() { glp_delete_prob(lp_); }
  GlpkChebyshev(const GlpkChebyshev&) = delete;
  GlpkChebyshev& operator=(const GlpkChebyshev&) = delete;

  /// The optimum, or nothing if GLPK does not find one.
  std::optional<Solution> solve(const Jacobian& jm, const Wrench& wrench) {
    for (int c = 0; c < kDof; ++c) {
      int index[kDrives + 1] = {0, 1, 2, 3, 4};
      double value[kDrives + 1] = {0.0, jm(0, c), jm(1, c), jm(2, c), jm(3, c)};
      glp_set_mat_row(lp_, c + 1, kDrives, index, value);
      glp_set_row_bnds(lp_, c + 1, GLP_FX, wrench(c), wrench(c));
    }
    if (glp_simplex(lp_, &options_) != 0 || glp_get_status(lp_) != GLP_OPT) return std::nullopt;
    Solution out;
    out.peak = glp_get_obj_val(lp_);
    for (int i = 0; i < kDrives; ++i) out.forces(i) = glp_get_col_prim(lp_, i + 1);
    return out;
  }

 private:
  static constexpr int kT = kDrives + 1;
  glp_prob* lp_;
  glp_smcp options_{};
};

}  // namespace archi::test
