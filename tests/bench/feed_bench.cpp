// archi-bench, time-optimal feed part: the whole plan of the paper's path per strategy (per
// path point in the counters), without and with the feed-change corners, one grid point's
// constraints (the model, λ eliminated), its two 2-variable LPs of the backward pass, and the same
// two LPs in (s̈, ṡ², λ) solved by GLPK. Run: archi-bench --benchmark_filter='Feed'.
#include <benchmark/benchmark.h>
#include <glpk.h>

#include <array>
#include <vector>

#include "archi/trajectory/path.hpp"
#include "archi/trajectory/time_optimal_feed.hpp"

namespace archi {
namespace {

const Segment& paper_path() {
  static const Segment path = paper_move_segment();
  return path;
}

constexpr double kStep = 1.0 / 200.0;     // Δ of the default grid
constexpr FeedInterval kNext{0.0, 20.0};  // a K_{i+1} of the paper's path (1/s²)

// The whole plan: 201 points, a backward and a forward pass. range(0): the strategy; range(1):
// 1 with every feed change the plan check covers (0.1 s ramp: four more corners per point, and
// passes until the tangents of √x settle), 0 without.
void BM_FeedPlan(benchmark::State& state) {
  const Machine machine;
  FeedPlanOptions options;
  options.strategy = static_cast<Strategy>(state.range(0));
  if (state.range(1) != 0)
    options.feed_change = {ControlSettings{}.feed_ramp_rate(), ControlSettings{}.continuity_slack,
                           0.0};
  for (auto _ : state)
    benchmark::DoNotOptimize(plan_time_optimal_feed(machine, paper_path(), options));
  state.counters["per_point"] =
      benchmark::Counter(options.intervals + 1.0, benchmark::Counter::kIsIterationInvariantRate |
                                                      benchmark::Counter::kInvert);
}
BENCHMARK(BM_FeedPlan)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->ArgNames({"strategy", "feed_changes"})
    ->Unit(benchmark::kMicrosecond);

// The paper's path's grid points, their constraints computed once: the LPs alone are timed.
struct PaperGrid {
  std::vector<FeedConstraints> raw, eliminated;
  PaperGrid() {
    const Machine machine;
    for (int i = 0; i <= 200; ++i) {
      FeedConstraints rows;
      feed_constraints(machine, Strategy::min_infinity, 0.0, paper_path(), i * kStep, 750.0, 2.5,
                       &rows);
      raw.push_back(rows);
      eliminated.push_back(eliminate_internal_force(rows));
    }
  }
};

const PaperGrid& paper_grid() {
  static const PaperGrid grid;
  return grid;
}

// One grid point's constraints under the minimum infinity norm: the model along the path and
// the elimination of λ.
void BM_FeedPointConstraints(benchmark::State& state) {
  const Machine machine;
  double s = 0.0;
  for (auto _ : state) {
    FeedConstraints raw;
    feed_constraints(machine, Strategy::min_infinity, 0.0, paper_path(), s, 750.0, 2.5, &raw);
    benchmark::DoNotOptimize(eliminate_internal_force(raw));
    s = s >= 1.0 ? 0.0 : s + kStep;
  }
}
BENCHMARK(BM_FeedPointConstraints);

// One grid point's step of the backward pass: max and min of ṡ² by projection on x.
void BM_FeedPointLp(benchmark::State& state) {
  const PaperGrid& grid = paper_grid();
  std::size_t i = 0;
  for (auto _ : state) {
    FeedInterval states;
    benchmark::DoNotOptimize(feasible_states(grid.eliminated[i], kStep, kNext, &states));
    if (++i == grid.eliminated.size()) i = 0;
  }
}
BENCHMARK(BM_FeedPointLp);

// The same two LPs in (u, x, λ), before the elimination, by GLPK's simplex: the problem built
// once, its rows replaced at each point.
void BM_FeedPointGlpk(benchmark::State& state) {
  const PaperGrid& grid = paper_grid();
  glp_prob* lp = glp_create_prob();
  glp_term_out(GLP_OFF);
  glp_add_cols(lp, 3);  // u, x, λ
  for (int c = 1; c <= 3; ++c) glp_set_col_bnds(lp, c, GLP_FR, 0.0, 0.0);
  const int count = grid.raw.front().count;  // the same rows at every point
  glp_add_rows(lp, count + 1);
  glp_smcp options;
  glp_init_smcp(&options);
  options.msg_lev = GLP_MSG_OFF;
  std::size_t i = 0;
  for (auto _ : state) {
    const FeedConstraints& raw = grid.raw[i];
    std::array<int, 4> index{0, 1, 2, 3};
    for (int r = 0; r < count; ++r) {
      const FeedRow& row = raw.rows[static_cast<std::size_t>(r)];
      std::array<double, 4> value{0.0, row.u, row.x, row.lambda};
      glp_set_mat_row(lp, r + 1, 3, index.data(), value.data());
      glp_set_row_bnds(lp, r + 1, GLP_UP, 0.0, row.bound);
    }
    std::array<double, 4> next{0.0, 2.0 * kStep, 1.0, 0.0};  // lo ≤ x + 2Δu ≤ hi
    glp_set_mat_row(lp, count + 1, 2, index.data(), next.data());
    glp_set_row_bnds(lp, count + 1, GLP_DB, kNext.lo, kNext.hi);
    glp_set_obj_coef(lp, 2, 1.0);
    glp_set_obj_dir(lp, GLP_MAX);
    glp_simplex(lp, &options);
    benchmark::DoNotOptimize(glp_get_obj_val(lp));
    glp_set_obj_dir(lp, GLP_MIN);
    glp_simplex(lp, &options);
    benchmark::DoNotOptimize(glp_get_obj_val(lp));
    if (++i == grid.raw.size()) i = 0;
  }
  glp_delete_prob(lp);
}
BENCHMARK(BM_FeedPointGlpk);

// The plan cut into the core's segments (10 ms smoothing, 2 ms knots).
void BM_FeedSegments(benchmark::State& state) {
  const FeedPlan plan = plan_time_optimal_feed(Machine{}, paper_path());
  for (auto _ : state) benchmark::DoNotOptimize(feed_segments(paper_path(), plan, 0.01));
}
BENCHMARK(BM_FeedSegments)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace archi
