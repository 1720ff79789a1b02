// archi-soak: a bounded endurance run. One archi-rtcore (simulated plant) and a scripted client
// that runs the example programs (resources/programs/*.ngc, planned with archi_program) and
// random moves back to back, changes strategy at random, and now and then presses e-stop and
// resets. At the end it prints ticks run, overruns, telemetry samples lost, faults by kind and
// the peak drive force seen in telemetry; it exits non-zero if that force ever exceeded the
// 750 N limit, or a fault other than the e-stops it pressed latched.
//
//   archi-soak [--seconds 120] [--seed 1]
#include <boost/program_options.hpp>

#include <algorithm>
#include <array>
#include <filesystem>
#include <iostream>
#include <map>
#include <random>

#include "archi/program/parse_program.hpp"
#include "archi/program/plan_program.hpp"
#include "process_harness.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;
namespace po = boost::program_options;

constexpr double kForceLimit_N = 750.0;

/// Reads every telemetry sample (keeping the heartbeat) and keeps the figures of the run.
class Monitor {
 public:
  explicit Monitor(CoreClient& core) : core_(core), batch_(kTelemetryRingSize) {
    core_.skip_telemetry();
  }

  void poll() {
    core_.heartbeat();
    const TelemetryRead r = core_.read_telemetry(batch_);
    dropped_ += r.dropped;
    for (std::size_t i = 0; i < r.count; ++i) {
      const TelemetrySample& s = batch_[i];
      if (samples_ > 0 && i > 0 && s.tick != last_tick_ + 1) ++gaps_;
      last_tick_ = s.tick;
      ++samples_;
      for (double f : s.drive_force) peak_force_ = std::max(peak_force_, std::abs(f));
      if (s.flags & kSaturated) ++saturated_;
      if (s.state == CoreState::fault && last_state_ != CoreState::fault) ++faults_[s.fault];
      last_state_ = s.state;
    }
  }
  /// Polls every 10 ms for `time`, or until `done` holds for the status.
  bool run_for(std::chrono::milliseconds time,
               const std::function<bool(const StatusSnapshot&)>& done = {}) {
    const auto end = std::chrono::steady_clock::now() + time;
    while (std::chrono::steady_clock::now() < end) {
      poll();
      if (done && done(core_.status())) return true;
      std::this_thread::sleep_for(10ms);
    }
    return !done;
  }

  std::uint64_t samples() const { return samples_; }
  std::uint64_t lost() const { return dropped_ + gaps_; }
  std::uint64_t saturated() const { return saturated_; }
  double peak_force() const { return peak_force_; }
  const std::map<FaultCode, int>& faults() const { return faults_; }

 private:
  CoreClient& core_;
  std::vector<TelemetrySample> batch_;
  std::uint64_t samples_ = 0, dropped_ = 0, gaps_ = 0, saturated_ = 0, last_tick_ = 0;
  double peak_force_ = 0.0;
  CoreState last_state_ = CoreState::disabled;
  std::map<FaultCode, int> faults_;
};

struct Counts {
  int programs = 0, moves = 0, estops = 0, strategy_changes = 0;
  std::map<std::string, int> refused;          ///< by reason
  std::map<std::string, std::string> example;  ///< the first message of each reason
  void refuse(const CommandReply& r) {
    const std::string reason(reject_reason_name(r.reason));
    if (++refused[reason] == 1) example[reason] = std::string(r.message());
  }
};

bool at_rest_enabled(const StatusSnapshot& s) {
  return s.state == CoreState::enabled && std::hypot(s.velocity[0], s.velocity[1]) < 0.005;
}

/// From any state to enabled at rest: wait out a stop, reset a fault, enable.
bool recover(CoreClient& core, Monitor& m) {
  m.run_for(30s, [](const StatusSnapshot& s) {
    return s.state != CoreState::stopping && s.state != CoreState::moving;
  });
  // The status lags the core by up to 20 ms: decide from the replies, not from it.
  if (core.status().state == CoreState::fault) {
    for (int i = 0; i < 100 && !core.reset().accepted; ++i) m.run_for(20ms);
  }
  const CommandReply r = core.enable();  // refused as wrong state when already enabled
  if (!r.accepted && r.reason != RejectReason::wrong_state) return false;
  return m.run_for(3s, at_rest_enabled);
}

/// Watches a motion to its end, pressing e-stop at a random instant with probability `p_estop`.
void watch_motion(CoreClient& core, Monitor& m, double seconds, std::mt19937& rng, double p_estop,
                  Counts& n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const bool estop = u(rng) < p_estop;
  const auto limit = std::chrono::milliseconds(static_cast<int>(seconds * 1000.0) + 3000);
  // The status is published at about 50 Hz: first see the motion begin.
  m.run_for(500ms, [](const StatusSnapshot& s) { return s.state == CoreState::moving; });
  if (estop) {
    m.run_for(std::chrono::milliseconds(static_cast<int>(u(rng) * seconds * 1000.0)));
    core.estop();
    ++n.estops;
  }
  m.run_for(limit, [](const StatusSnapshot& s) {
    return s.state != CoreState::moving && s.state != CoreState::stopping &&
           s.program != ProgramState::running;
  });
}

int soak(double seconds, unsigned seed) {
  const std::string shm = test::unique_shm_name();
  const std::string config = ARCHI_SOURCE_DIR "/resources/archi.toml";
  auto core_process = test::start_core(shm, {"--config", config});
  CoreClient core = test::connect_when_up(shm);
  Monitor m(core);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::filesystem::path> programs;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(ARCHI_SOURCE_DIR "/resources/programs")))
    if (e.path().extension() == ".ngc") programs.push_back(e.path());
  std::sort(programs.begin(), programs.end());
  Counts n;
  int stuck = 0;
  const std::array<Strategy, 3> strategies{Strategy::two_arm, Strategy::min_euclidean,
                                           Strategy::min_infinity};
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  const std::uint64_t ticks_before = core.status().loop.ticks;
  while (std::chrono::steady_clock::now() < end) {
    if (!recover(core, m)) {
      const StatusSnapshot st = core.status();
      std::cerr << "archi-soak: cannot bring the core back to enabled at rest: "
                << state_name(st.state) << ", program " << program_state_name(st.program)
                << ", speed " << std::hypot(st.velocity[0], st.velocity[1]) << " m/s "
                << st.fault_message() << "\n";
      ++stuck;
      break;
    }
    if (u(rng) < 0.3) {
      const Strategy s = strategies[static_cast<std::size_t>(rng() % 3)];
      const CommandReply r = core.select_strategy(s, s == Strategy::two_arm ? 100.0 * u(rng) : 0.0);
      if (r.accepted) {
        ++n.strategy_changes;
      } else {
        n.refuse(r);
      }
    }
    const Pose here = from_wire(core.status().setpoint);
    if (u(rng) < 0.5 && !programs.empty()) {
      const auto& file = programs[static_cast<std::size_t>(rng() % programs.size())];
      ProgramPlanning planning;
      planning.feed_override = 0.5 + u(rng);
      const PlannedProgram plan = plan_program(load_program(file), here, planning);
      if (!plan) {
        std::cerr << "archi-soak: " << file.filename().string() << ": " << to_string(plan.error())
                  << "\n";
        return 2;
      }
      CommandReply r = core.send_program(plan->segments);
      if (r.accepted) r = core.start_program();
      if (!r.accepted) {
        n.refuse(r);
        continue;
      }
      ++n.programs;
      watch_motion(core, m, plan->duration(), rng, 0.15, n);
    } else {
      const Pose target(1.0 + 0.3 * u(rng), -0.75 + 0.35 * u(rng),
                        radians(-180.0 + 360.0 * u(rng)));
      const double duration = 0.4 + 1.6 * u(rng);
      const CommandReply r =
          core.move_to(target, duration, u(rng) < 0.5 ? Profile::sine_ramp : Profile::quintic);
      if (!r.accepted) {
        n.refuse(r);
        continue;
      }
      ++n.moves;
      watch_motion(core, m, duration, rng, 0.1, n);
    }
  }
  m.run_for(200ms);
  const StatusSnapshot st = core.status();
  int unexpected = 0;
  std::cout << "archi-soak: " << seconds << " s, seed " << seed << "\n"
            << "  ticks run        " << st.loop.ticks - ticks_before << " (" << st.tick
            << " since start)\n"
            << "  overruns         " << st.loop.overruns << "\n"
            << "  samples          " << m.samples() << " read, " << m.lost() << " lost\n"
            << "  programs         " << n.programs << ", moves " << n.moves << ", strategy changes "
            << n.strategy_changes << ", e-stops " << n.estops << "\n"
            << "  refused          ";
  for (const auto& [reason, count] : n.refused) std::cout << reason << " " << count << "; ";
  for (const auto& [reason, text] : n.example) std::cout << "\n    e.g. " << reason << ": " << text;
  std::cout << "\n  faults           ";
  for (const auto& [fault, count] : m.faults()) {
    std::cout << fault_name(fault) << " " << count << "; ";
    if (fault != FaultCode::estop) unexpected += count;
  }
  std::cout << "\n  peak drive force " << m.peak_force() << " N (limit " << kForceLimit_N << " N), "
            << m.saturated() << " saturated ticks\n";
  if (m.peak_force() > kForceLimit_N) {
    std::cout << "FAIL: a drive force above the limit\n";
    return 1;
  }
  if (stuck > 0) {
    std::cout << "FAIL: the script could not bring the machine back to enabled at rest\n";
    return 1;
  }
  if (unexpected > 0) {
    std::cout << "FAIL: " << unexpected << " faults other than the e-stops pressed\n";
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace archi

namespace po = boost::program_options;

int main(int argc, char** argv) {
  double seconds = 120.0;
  unsigned seed = 1;
  po::options_description options(
      "archi-soak: programs, moves, strategy changes and e-stops against archi-rtcore");
  options.add_options()("help,h", "this help")(
      "seconds", po::value(&seconds)->default_value(seconds), "how long to run")(
      "seed", po::value(&seed)->default_value(seed), "random seed of the script");
  try {
    po::variables_map vm;
    po::store(po::parse_command_line(argc, argv, options), vm);
    po::notify(vm);
    if (vm.count("help")) {
      std::cout << options;
      return 0;
    }
    if (!(seconds > 0.0)) throw std::invalid_argument("--seconds must be positive");
    return archi::soak(seconds, seed);
  } catch (const std::exception& e) {
    std::cerr << "archi-soak: " << e.what() << "\n";
    return 2;
  }
}
