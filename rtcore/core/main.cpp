// archi-rtcore: the real-time core. Options and set-up here; the loop is archi_core's.
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>

#include "archi/plant/simulated_drives.hpp"
#include "archi/protocol/core_endpoint.hpp"
#include "core.hpp"
#include "loop_runner.hpp"
#include "options.hpp"

namespace {

archi::StopSignals g_stop_signals{0};

extern "C" void on_signal(int) { g_stop_signals.fetch_add(1, std::memory_order_relaxed); }

int run(const archi::CoreOptions& options) {
  using namespace archi;
  MachineConfig config;
  const std::optional<std::filesystem::path> file =
      options.config ? options.config
                     : find_machine_config(std::filesystem::read_symlink("/proc/self/exe"));
  if (file) {
    config = load_machine_config(*file);
    std::cerr << "archi-rtcore: configuration " << file->string() << "\n";
  } else {
    std::cerr << "archi-rtcore: no configuration file found: compiled defaults\n";
  }

  // Machine `shm_name` is this process's for its lifetime (the kernel releases it on exit).
  std::unique_ptr<CoreEndpoint> endpoint = CoreEndpoint::open(options.shm_name);

  SimulatedDrives drives(config, options.start_pose);
  LogRing log;
  Planner planner(config.machine);
  CoreSettings settings;
  settings.pose_hint = options.start_pose;
  settings.measured_period = false;  // --plant sim: the plant's clock is the tick count
  // The simulated plant waits for the loop: a stall cannot move it, so no stall latches unless
  // --stall-limit-ms asks for the supervision.
  settings.stall_limit = options.stall_limit.value_or(std::numeric_limits<double>::infinity());
  auto core = std::make_unique<Core>(config, drives, endpoint->areas(), planner, log, settings);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);  // a closed log pipe must not kill the machine's controller
  RealtimeSetup setup;
  {
    ServiceThread service(planner, log);  // before the loop thread turns real-time
    setup = enter_realtime(options.realtime);
    if (!setup.realtime()) {
      std::cerr << "archi-rtcore: WARNING: *** NOT REAL-TIME *** " << setup.description
                << "\narchi-rtcore: WARNING: the loop runs at normal priority; its timing is not "
                   "guaranteed (flagged in the status)\n";
    }
    core->set_realtime(setup);
    std::cerr << "archi-rtcore: pid " << getpid() << ", machine '" << options.shm_name
              << "' (@archi-rtcore/" << options.shm_name << "), "
              << drives.name() << ", period " << config.control.period * 1e6 << " us, "
              << setup.description << "\n";
    const auto period_ns = std::int64_t{std::llround(config.control.period * 1e9)};
    if (!run_loop(*core, period_ns, g_stop_signals, options.duration)) {
      std::cerr << "archi-rtcore: a second stop signal during the controlled stop: drives cut at once\n";
    }
    core->shutdown();
  }

  const LoopSummary s = core->statistics().summary();
  std::cerr << "archi-rtcore: " << s.ticks << " ticks, " << s.overruns << " overruns; wake-up latency p50 "
            << s.wake_latency.p50_us << " p99 " << s.wake_latency.p99_us << " p99.9 "
            << s.wake_latency.p999_us << " max " << s.wake_latency.max_us << " us; compute p99 "
            << s.compute.p99_us << " max " << s.compute.max_us << " us\n";
  if (options.stats_json) {
    std::ofstream out(*options.stats_json);
    out << core->statistics().to_json(setup.realtime(), setup.description);
    if (!out) {
      std::cerr << "archi-rtcore: cannot write " << options.stats_json->string() << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::optional<archi::CoreOptions> options = archi::parse_options(argc, argv);
    if (!options) return 0;
    return run(*options);
  } catch (const std::exception& e) {
    std::cerr << "archi-rtcore: " << e.what() << "\n";
    return 2;
  }
}
