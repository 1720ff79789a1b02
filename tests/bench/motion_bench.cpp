// archi-bench, motion part: one control tick of the Cartesian controller (forward model, PD,
// feed-forward, distribution, limit), one plant tick, the paper's whole move simulated, and the
// plan check per second of motion.
// Run: archi-bench --benchmark_filter='Control|Plant|Simulate|PlanCheck'.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <vector>

#include "archi/control/cartesian_controller.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/motion/simulation.hpp"
#include "archi/plant/plant.hpp"
#include "archi/trajectory/path.hpp"

namespace archi {
namespace {

const Segment& paper_move() {
  static const Segment move =
      line_segment(Pose(0.95, -0.5, kPi / 2.0), Pose(1.35, -0.65, 0.0), 0.4, Profile::sine_ramp);
  return move;
}

// The encoder readings and setpoints of every tick of the paper's move, recorded once from a
// closed-loop run, so that the controller sees a real motion.
struct PaperTicks {
  std::vector<DrivePositions> encoders;
  std::vector<Setpoint> setpoints;
  PaperTicks() {
    SimulationOptions opt;
    opt.settle_time = 0.0;
    for (const TickSample& s : simulate(MachineConfig{}, paper_move(), opt).samples) {
      encoders.push_back(s.encoders);
      setpoints.push_back(s.desired);
    }
  }
};

const PaperTicks& paper_ticks() {
  static const PaperTicks ticks;
  return ticks;
}

// One tick under each strategy (0 two-arm, 1 euclidean, 2 infinity).
void BM_ControlTick(benchmark::State& state) {
  const PaperTicks& t = paper_ticks();
  ControlSettings settings;
  settings.strategy = static_cast<Strategy>(state.range(0));
  CartesianController ctl(Machine{}, settings);
  std::size_t k = 0;
  ctl.reset(t.setpoints[0].pose);
  for (auto _ : state) {
    benchmark::DoNotOptimize(ctl.step(t.encoders[k], t.setpoints[k], 0.0005));
    if (++k == t.encoders.size()) {
      k = 0;
      state.PauseTiming();
      ctl.reset(t.setpoints[0].pose);
      state.ResumeTiming();
    }
  }
  state.SetLabel(std::string(strategy_name(settings.strategy)));
}
BENCHMARK(BM_ControlTick)->DenseRange(0, kStrategies - 1);

// One 500 µs period of the plant: the default 10 RK4 substeps. The command is an internal
// force (λ·k), so that the plant does the full work forever without drifting off.
void BM_PlantTick(benchmark::State& state) {
  const MachineConfig cfg;
  const Pose centre(1.15, -0.55, 0.0);
  Plant plant(cfg, centre);
  plant.command(100.0 * null_vector(*jacobian(cfg.machine.geometry, centre)));
  for (auto _ : state) {
    plant.advance(cfg.control.period);
    benchmark::DoNotOptimize(plant.pose());
  }
  if (plant.faults() != 0) state.SkipWithError("the plant left its workspace");
}
BENCHMARK(BM_PlantTick);

// The paper's move and 0.1 s of settle (1000 ticks) under one strategy, plan check included:
// what archi-sim does three times.
void BM_SimulatePaperMove(benchmark::State& state) {
  MachineConfig cfg;
  cfg.control.strategy = static_cast<Strategy>(state.range(0));
  SimulationOptions opt;
  opt.record = false;
  for (auto _ : state) benchmark::DoNotOptimize(simulate(cfg, paper_move(), opt).peaks);
  state.SetLabel(std::string(strategy_name(cfg.control.strategy)));
}
BENCHMARK(BM_SimulatePaperMove)->DenseRange(0, kStrategies - 1)->Unit(benchmark::kMillisecond);

// The plan check of the paper's path done in 10 s under one strategy: 20,000 samples, each at
// the programmed feed and at the corners of every feed change (plan_check.hpp). Time per
// second of motion = the figure / 10.
void BM_PlanCheck10sOfMotion(benchmark::State& state) {
  MachineConfig cfg;
  cfg.control.strategy = static_cast<Strategy>(state.range(0));
  const Segment move =
      line_segment(Pose(0.95, -0.5, kPi / 2.0), Pose(1.35, -0.65, 0.0), 10.0, Profile::sine_ramp);
  for (auto _ : state) benchmark::DoNotOptimize(check_plan(cfg.machine, cfg.control, move).ok);
  state.SetLabel(std::string(strategy_name(cfg.control.strategy)));
}
BENCHMARK(BM_PlanCheck10sOfMotion)->DenseRange(0, kStrategies - 1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace archi
