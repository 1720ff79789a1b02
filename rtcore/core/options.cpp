#include "options.hpp"

#include "archi/model/pose_text.hpp"

#include <boost/program_options.hpp>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace po = boost::program_options;

namespace archi {

std::filesystem::path default_state_dir() {
  std::filesystem::path system = "/var/lib/archi";
  std::error_code ec;
  if (std::filesystem::is_directory(system, ec)) return system;
  // Read once at start-up, before any thread.
  const char* xdg = std::getenv("XDG_STATE_HOME");  // NOLINT(concurrency-mt-unsafe)
  if (xdg && *xdg) return std::filesystem::path(xdg) / "archi";
  const char* home = std::getenv("HOME");  // NOLINT(concurrency-mt-unsafe)
  if (home && *home) return std::filesystem::path(home) / ".local/state/archi";
  return system;
}

std::optional<CoreOptions> parse_options(int argc, char** argv) {
  CoreOptions o;
  std::string start_pose;
  std::string config, stats_json, state_dir;
  po::options_description d(
      "archi-rtcore: the real-time core of ARCHI (2 kHz control loop, shared-memory protocol)\n\n"
      "Options");
  d.add_options()("help,h", "print this help and exit")(
      "config", po::value(&config),
      "machine configuration (TOML); default: resources/archi.toml "
      "beside the program or in the source tree, /etc/archi/archi.toml, "
      "else compiled defaults")("shm-name", po::value(&o.shm_name)->default_value(o.shm_name),
                                "shared memory segment name")(
      "priority", po::value(&o.realtime.priority)->default_value(o.realtime.priority),
      "SCHED_FIFO priority (1..99)")("cpu",
                                     po::value(&o.realtime.cpu)->default_value(o.realtime.cpu),
                                     "pin the loop to this CPU (-1: no pinning)")(
      "plant", po::value(&o.plant)->default_value(o.plant),
      "drive I/O backend: sim (the simulated plant, in real time), comedi (DAQ boards through "
      "Comedi, [hardware] in the configuration), comedi-sim (the Comedi backend against a "
      "simulated board)")("no-realtime", "run at normal priority without locking memory")(
      "duration", po::value(&o.duration)->default_value(0.0),
      "run this many seconds, then stop (0: until SIGINT/SIGTERM)")(
      "stats-json", po::value(&stats_json), "write the loop statistics to this file at exit")(
      "start-pose", po::value(&start_pose),
      "simulated plant's (or simulated board's) start pose x,y,theta (m, m, deg); default: the "
      "paper's start, 0.95,-0.5,90")(
      "stall-limit-ms", po::value<double>(),
      "latch 'loop stalled' when two ticks are further apart than this with the drives on "
      "(default: off on the simulated plant, which waits for the loop; 2.5 ms on drives)")(
      "state-dir", po::value(&state_dir),
      "where the work offsets are kept across restarts (work-offsets.toml); default: "
      "/var/lib/archi where it exists, else $XDG_STATE_HOME/archi or ~/.local/state/archi");
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(d).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw std::invalid_argument(std::string(e.what()) + " (see --help)");
  }
  if (vm.count("help")) {
    std::cout << d << "\n";
    return std::nullopt;
  }
  o.realtime.enabled = vm.count("no-realtime") == 0;
  if (o.realtime.priority < 1 || o.realtime.priority > 99) {
    throw std::invalid_argument("--priority must be in 1..99, got " +
                                std::to_string(o.realtime.priority));
  }
  if (o.plant != "sim" && o.plant != "comedi" && o.plant != "comedi-sim") {
    throw std::invalid_argument("--plant '" + o.plant + "': sim, comedi or comedi-sim");
  }
  if (!(o.duration >= 0.0)) throw std::invalid_argument("--duration must be 0 or more seconds");
  if (o.shm_name.empty() || o.shm_name.find('/') != std::string::npos) {
    throw std::invalid_argument("--shm-name must be a plain name without '/'");
  }
  if (vm.count("stall-limit-ms")) {
    const double ms = vm["stall-limit-ms"].as<double>();
    if (!(ms >= 1.0 && ms <= 10000.0)) {
      throw std::invalid_argument("--stall-limit-ms must be in [1, 10000] ms, got " +
                                  std::to_string(ms));
    }
    o.stall_limit = ms * 1e-3;
  }
  if (!config.empty()) o.config = config;
  if (!stats_json.empty()) o.stats_json = stats_json;
  o.state_dir = state_dir.empty() ? default_state_dir() : std::filesystem::path(state_dir);
  if (!start_pose.empty()) o.start_pose = parse_pose_text(start_pose, "--start-pose");
  return o;
}

}  // namespace archi
