// archi-rtcore: the real-time core. Options and set-up here; the loop is archi_core's.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include <atomic>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "archi/plant/simulated_drives.hpp"
#include "comedi_drives.hpp"
#ifdef ARCHI_COMEDI_SIM
#include "sim_board.hpp"
#endif
#include "archi/protocol/core_endpoint.hpp"
#include "core.hpp"
#include "loop_runner.hpp"
#include "options.hpp"

namespace {

archi::StopSignals g_stop_signals{0};

#ifdef ARCHI_COMEDI_SIM
constexpr bool kSimulatedBoard = true;  // this build links the simulated board for libcomedi
#else
constexpr bool kSimulatedBoard = false;  // this build links libcomedi

/// --plant comedi-sim runs the same core linked against the simulated board instead of
/// libcomedi: a second executable, archi-rtcore-comedi-sim, beside this one (build tree) or in
/// the package's libexec folder. exec keeps the pid, the arguments and the environment.
[[noreturn]] void exec_simulated_board_build(char** argv) {
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe");
  const std::vector<std::filesystem::path> candidates{
      self.parent_path() / "archi-rtcore-comedi-sim",
      std::filesystem::path(ARCHI_LIBEXEC_DIR) / "archi-rtcore-comedi-sim"};
  for (const auto& c : candidates) {
    if (::access(c.c_str(), X_OK) == 0) {
      ::execv(c.c_str(), argv);
      throw std::runtime_error("--plant comedi-sim: cannot run " + c.string() + ": " +
                               std::generic_category().message(errno));
    }
  }
  throw std::runtime_error("--plant comedi-sim: archi-rtcore-comedi-sim is not installed beside " +
                           self.string() + " nor in " ARCHI_LIBEXEC_DIR);
}
#endif

/// The drive backend `options.plant` names, and the core settings that go with it.
std::unique_ptr<archi::DriveIo> make_drives(const archi::CoreOptions& options,
                                            const archi::MachineConfig& config,
                                            archi::CoreSettings& settings) {
  using namespace archi;
  if (options.plant == "sim") {
    settings.plant = PlantKind::simulated;
    settings.pose_hint = options.start_pose;
    settings.measured_period = false;  // --plant sim: the plant's clock is the tick count
    // The simulated plant waits for the loop: a stall cannot move it, so no stall latches unless
    // --stall-limit-ms asks for the supervision.
    settings.stall_limit = options.stall_limit.value_or(std::numeric_limits<double>::infinity());
    return std::make_unique<SimulatedDrives>(config, options.start_pose);
  }
  // Incremental encoders: not homed at start; the pose assumed until homing is the park pose.
  const HomingSettings& h = config.homing;
  settings.pose_hint = Pose(h.safe_pose[0], h.safe_pose[1], h.safe_pose[2]);
  settings.start_homed = false;
  if (options.plant == "comedi") {
    if (kSimulatedBoard)
      throw std::invalid_argument(
          "--plant comedi: this is the simulated board's build; run archi-rtcore");
    settings.plant = PlantKind::hardware;
    if (options.stall_limit)
      settings.stall_limit = *options.stall_limit;  // else the hardware default
    return std::make_unique<ComediDrives>(config.hardware,
                                          "Comedi " + config.hardware.force_device);
  }
#ifdef ARCHI_COMEDI_SIM
  // The simulated board's plant also advances one period per write: its clock is the tick count.
  settings.plant = PlantKind::simulated_board;
  settings.measured_period = false;
  settings.stall_limit = options.stall_limit.value_or(std::numeric_limits<double>::infinity());
  attach_simulated_board(config, options.start_pose);
  return std::make_unique<ComediDrives>(config.hardware, "simulated Comedi board");
#else
  throw std::logic_error("--plant comedi-sim is handled before run()");
#endif
}

/// The work offsets the core starts with, from the state file in `dir`, and the status line
/// about them; a refused file is said loudly on stderr.
std::string start_work_offsets(const std::filesystem::path& dir, archi::WorkOffsets& table) {
  using namespace archi;
  const std::filesystem::path file = dir / kWorkOffsetFileName;
  const WorkOffsetFile read = read_work_offsets(file);
  table = read.table;
  if (!read.problem.empty()) {
    std::cerr << "archi-rtcore: WARNING: *** WORK OFFSETS RESET TO ZERO *** " << read.problem
              << "\n";
    return "RESET TO ZERO: the state file was refused (see the core's log); set them again";
  }
  std::cerr << "archi-rtcore: work offsets " << (read.found ? "from " : "(none yet: zero) kept in ")
            << file.string() << ", " << work_system_name(table.active) << " active\n";
  return "kept in " + file.string();
}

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

  CoreSettings settings;
  std::unique_ptr<DriveIo> backend;
  try {
    backend = make_drives(options, config, settings);
  } catch (const HardwareError& e) {
    throw std::runtime_error(std::string("drive backend: ") + e.what() +
                             (file ? " (configuration " + file->string() + ")" : ""));
  }
  DriveIo& drives = *backend;
  LogRing log;
  Planner planner(config.machine);
  auto core = std::make_unique<Core>(config, drives, endpoint->areas(), planner, log, settings);
  WorkOffsetStore offset_store(options.state_dir / kWorkOffsetFileName);
  WorkOffsets offsets;
  const std::string offsets_note = start_work_offsets(options.state_dir, offsets);
  core->keep_work_offsets(offsets, &offset_store, offsets_note);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);  // a closed log pipe must not kill the machine's controller
  RealtimeSetup setup;
  {
    ServiceThread service(planner, log, &offset_store);  // before the loop turns real-time
    setup = enter_realtime(options.realtime);
    if (!setup.realtime()) {
      std::cerr << "archi-rtcore: WARNING: *** NOT REAL-TIME *** " << setup.description
                << "\narchi-rtcore: WARNING: the loop runs at normal priority; its timing is not "
                   "guaranteed (flagged in the status)\n";
    }
    core->set_realtime(setup);
    std::cerr << "archi-rtcore: pid " << getpid() << ", machine '" << options.shm_name
              << "' (@archi-rtcore/" << options.shm_name << "), " << drives.name() << ", period "
              << config.control.period * 1e6 << " us, " << setup.description << "\n";
    const auto period_ns = std::int64_t{std::llround(config.control.period * 1e9)};
    if (!run_loop(*core, period_ns, g_stop_signals, options.duration)) {
      std::cerr
          << "archi-rtcore: a second stop signal during the controlled stop: drives cut at once\n";
    }
    core->shutdown();
  }

  const LoopSummary s = core->statistics().summary();
  std::cerr << "archi-rtcore: " << s.ticks << " ticks, " << s.overruns
            << " overruns; wake-up latency p50 " << s.wake_latency.p50_us << " p99 "
            << s.wake_latency.p99_us << " p99.9 " << s.wake_latency.p999_us << " max "
            << s.wake_latency.max_us << " us; compute p99 " << s.compute.p99_us << " max "
            << s.compute.max_us << " us\n";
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
#ifndef ARCHI_COMEDI_SIM
    if (options->plant == "comedi-sim") exec_simulated_board_build(argv);
#endif
    return run(*options);
  } catch (const std::exception& e) {
    std::cerr << "archi-rtcore: " << e.what() << "\n";
    return 2;
  }
}
