// archi-ctl: the command-line client of archi-rtcore, on the protocol's client library.
//
//   archi-ctl [--shm-name NAME] COMMAND [options]
//
// Exit status: 0 done; 1 refused by the core, fault or timeout; 2 bad usage; 3 no core or
// core lost; 130 a program run interrupted by Ctrl-C (stopped along its path, at rest).
#include <algorithm>
#include <boost/program_options.hpp>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/model/pose_text.hpp"
#include "archi/protocol/client.hpp"
#include "ctl_errors.hpp"
#include "fastest_move.hpp"
#include "motion_wait.hpp"
#include "recorder.hpp"
#include "report.hpp"
#include "run_program.hpp"

namespace po = boost::program_options;
using namespace std::chrono_literals;

namespace {

using archi::ctl::CoreLost;
using archi::ctl::kCoreLost;
using archi::ctl::kRefused;
using archi::ctl::kUsage;
using archi::ctl::Usage;

constexpr const char* kUsageText =
    "usage: archi-ctl [--shm-name NAME] COMMAND [options]\n\n"
    "commands:\n"
    "  status [--json]                         the core's state, pose, loop timing\n"
    "  enable | disable | estop | reset        drives on / off, e-stop, clear a latched fault\n"
    "  home [--timeout s]                      homing: search the home switches, then the safe "
    "pose\n"
    "  strategy two-arm|euclidean|infinity [--preload N]\n"
    "  move --to x,y,theta --duration s [--profile sine-ramp|quintic] [--no-wait]\n"
    "                                          metres and degrees; waits until the move ends\n"
    "  move --to x,y,theta --fastest [--config FILE] [--no-wait]\n"
    "                                          as fast as the drives allow under the core's\n"
    "                                          strategy (the default without --duration when\n"
    "                                          [motion] feed_planning = \"time-optimal\")\n"
    "  run FILE [--feed-override PERCENT] [--from-line N] [--no-wait] [--config FILE]\n"
    "      [--feed programmed|time-optimal]    load, check and run a G-code program to its end;\n"
    "                                          time-optimal: as fast as the drives allow, never\n"
    "                                          above F (default: [motion] feed_planning);\n"
    "                                          Ctrl-C stops it along its path (exit 130)\n"
    "  stop                                    stop a move or program along its path\n"
    "  jog --axis x|y|theta --speed v --seconds t   m/s or deg/s, renewing the lease\n"
    "  wait [--timeout s]                      until the motion ends or faults\n"
    "  record --seconds t --csv FILE           telemetry of every tick, written as it comes\n"
    "  ping [--count N]                        command round trip through the core (us)\n"
    "  offset                                  the work offsets (G54..G59, G92) and the active "
    "one\n"
    "  offset G54..G59|G92 --set x,y,theta     set that work zero (machine coordinates, metres "
    "and degrees)\n"
    "  offset G54..G59|G92 --here              touch off: the current pose becomes its zero\n"
    "  offset --select G54..G59                make it the active work system\n\n"
    "exit status: 0 done; 1 refused, fault or timeout (a program: with its line); 2 bad usage;\n"
    "3 no core or core lost; 130 run interrupted by Ctrl-C (stopped along the path, at rest)\n";

po::variables_map parse(const std::vector<std::string>& args, const po::options_description& d,
                        const po::positional_options_description* positional = nullptr) {
  po::variables_map vm;
  try {
    po::command_line_parser p(args);
    p.options(d);
    if (positional) p.positional(*positional);
    po::store(p.run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw Usage(e.what());
  }
  return vm;
}

archi::Pose parse_pose_deg(const std::string& text) {
  try {
    return archi::parse_pose_text(text, "--to");
  } catch (const std::invalid_argument& e) {
    throw Usage(e.what());
  }
}

/// Prints the reply; exit status for it.
int report(const archi::CommandReply& r, const char* what) {
  if (r.accepted) {
    std::cout << what << ": " << r.message() << "\n";
    return 0;
  }
  std::cerr << "archi-ctl: " << what << " refused (" << archi::reject_reason_name(r.reason)
            << "): " << r.message() << "\n";
  return kRefused;
}

int cmd_status(archi::CoreClient& core, const std::vector<std::string>& args) {
  po::options_description d("status");
  d.add_options()("json", "print JSON");
  const auto vm = parse(args, d);
  const archi::StatusSnapshot s = core.status();
  if (vm.count("json"))
    archi::print_status_json(std::cout, s);
  else
    archi::print_status(std::cout, s);
  return 0;
}

int cmd_strategy(archi::CoreClient& core, const std::vector<std::string>& args) {
  std::string name;
  double preload = 0.0;
  po::options_description d("strategy");
  d.add_options()("name", po::value(&name)->required(), "two-arm, euclidean or infinity")(
      "preload", po::value(&preload), "N, two-arm strategy");
  po::positional_options_description p;
  p.add("name", 1);
  parse(args, d, &p);
  const std::optional<archi::Strategy> s = archi::parse_strategy(name);
  if (!s) throw Usage("unknown strategy '" + name + "': two-arm, euclidean or infinity");
  return report(core.select_strategy(*s, preload), "strategy");
}

/// The machine configuration archi-ctl plans with: `file`, or the one the core found.
archi::MachineConfig machine_config(const std::string& file) {
  const std::optional<std::filesystem::path> found =
      file.empty() ? archi::find_machine_config(std::filesystem::read_symlink("/proc/self/exe"))
                   : std::optional<std::filesystem::path>(file);
  return found ? archi::load_machine_config(*found) : archi::MachineConfig{};
}

int cmd_move(archi::CoreClient& core, const std::vector<std::string>& args) {
  std::string to, profile = "sine-ramp", config;
  double duration = 0.0;
  po::options_description d("move");
  d.add_options()("to", po::value(&to)->required(), "x,y,theta (m, m, deg)")(
      "duration", po::value(&duration), "s")("profile", po::value(&profile),
                                             "sine-ramp or quintic")(
      "fastest", "as fast as the drives allow under the core's strategy")(
      "config", po::value(&config), "machine configuration (the drives' limits, [motion])")(
      "no-wait", "return once the core accepted the move, handing the motion over to the core");
  const auto vm = parse(args, d);
  const bool timed = vm.count("duration") != 0;
  if (timed && vm.count("fastest")) throw Usage("move: --duration or --fastest, not both");
  if (!timed) {
    const archi::MachineConfig machine = machine_config(config);
    if (vm.count("fastest") == 0 && machine.path.feed_planning != archi::FeedPlanning::time_optimal)
      throw Usage(
          "move: --duration s, or --fastest (as fast as the drives allow; the default where "
          "[motion] feed_planning = \"time-optimal\")");
    if (vm.count("profile")) throw Usage("move: --profile applies to a timed move (--duration)");
    return archi::ctl::fastest_move(core, parse_pose_deg(to), machine, vm.count("no-wait") == 0);
  }
  if (vm.count("config")) throw Usage("move: --config applies to --fastest");
  archi::Profile law;
  if (profile == "sine-ramp")
    law = archi::Profile::sine_ramp;
  else if (profile == "quintic")
    law = archi::Profile::quintic;
  else
    throw Usage("unknown profile '" + profile + "': sine-ramp or quintic");
  const int rc = report(core.move_to(parse_pose_deg(to), duration, law), "move");
  if (rc != 0 || vm.count("no-wait")) return rc;
  return archi::ctl::wait_for_rest(core, duration + 5.0);
}

int cmd_run(archi::CoreClient& core, const std::vector<std::string>& args) {
  std::string file, config, feed;
  double percent = 100.0;
  int from_line = 0;
  po::options_description d("run");
  d.add_options()("file", po::value(&file)->required(), "G-code program (.ngc)")(
      "config", po::value(&config), "machine configuration ([motion], the drives' limits)")(
      "feed-override", po::value(&percent), "percent, 0 to 150")("feed", po::value(&feed),
                                                                 "programmed or time-optimal")(
      "from-line", po::value(&from_line), "start at this program line, approached by a G0")(
      "no-wait", "return once the program started, handing it over to the core");
  po::positional_options_description p;
  p.add("file", 1);
  const auto vm = parse(args, d, &p);
  if (!(percent >= 0.0 && percent <= 100.0 * archi::kMaxFeedOverride))
    throw Usage(
        "--feed-override must be a percentage from 0 to 150 (above 100, the core runs what the "
        "program's plan check covered)");
  archi::ctl::RunRequest request;
  request.file = file;
  // The [motion] settings the console plans with: the same file the core found, unless told.
  request.config = machine_config(config);
  if (vm.count("feed")) {
    if (feed != "programmed" && feed != "time-optimal")
      throw Usage("--feed must be programmed or time-optimal, not '" + feed + "'");
    request.config.path.feed_planning = feed == "time-optimal" ? archi::FeedPlanning::time_optimal
                                                               : archi::FeedPlanning::programmed;
  }
  request.feed_override = percent / 100.0;
  if (vm.count("from-line")) request.from_line = from_line;
  request.wait = vm.count("no-wait") == 0;
  return archi::ctl::run_program(core, request);
}

int cmd_jog(archi::CoreClient& core, const std::vector<std::string>& args) {
  std::string axis;
  double speed = 0.0, seconds = 0.0;
  po::options_description d("jog");
  d.add_options()("axis", po::value(&axis)->required(), "x, y or theta")(
      "speed", po::value(&speed)->required(), "m/s (x, y) or deg/s (theta)")(
      "seconds", po::value(&seconds)->required(), "how long");
  parse(args, d);
  archi::PoseRate v = archi::PoseRate::Zero();
  if (axis == "x")
    v.x() = speed;
  else if (axis == "y")
    v.y() = speed;
  else if (axis == "theta")
    v.z() = archi::radians(speed);
  else
    throw Usage("--axis must be x, y or theta, not '" + axis + "'");
  if (!(seconds >= 0.0) || !std::isfinite(seconds))
    throw Usage("--seconds must be a non-negative number");
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  archi::CommandReply r = core.jog(v);
  if (const int rc = report(r, "jog"); rc != 0) return rc;
  while (std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(50ms);  // a third of the lease
    r = core.jog(v);
    if (!r.accepted) return report(r, "jog");
  }
  report(core.jog(archi::PoseRate::Zero()), "jog");
  return archi::ctl::wait_for_rest(core, 5.0);
}

/// Starts homing and follows it to its end (the safe pose reached, or why not).
int cmd_home(archi::CoreClient& core, const std::vector<std::string>& args) {
  double timeout = 120.0;
  po::options_description d("home");
  d.add_options()("timeout", po::value(&timeout), "s");
  parse(args, d);
  const archi::StatusSnapshot before = core.status();
  if (const int rc = report(core.home(), "home"); rc != 0) return rc;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  bool started = false;
  for (;;) {
    core.heartbeat();
    if (!core.core_alive()) throw CoreLost("core lost while homing");
    const archi::StatusSnapshot s = core.status();
    // The reply can arrive before a status that shows the command is published, and a status
    // read before it was sent may miss earlier commands: judge only once homing has been seen
    // under way, or a status counts this command and is a few ticks newer.
    started = started || s.homing != 0;
    if (!started &&
        (s.commands_accepted <= before.commands_accepted || s.tick <= before.tick + 2)) {
      std::this_thread::sleep_for(2ms);
      continue;
    }
    if (s.state == archi::CoreState::fault) {
      std::cerr << "archi-ctl: fault while homing: " << archi::fault_name(s.fault) << ": "
                << s.fault_message() << "\n";
      return kRefused;
    }
    if (s.homing == 0 && !archi::ctl::in_motion(s.state)) {
      if (!s.homed) {
        std::cerr << "archi-ctl: " << s.homing_message() << "\n";
        return kRefused;
      }
      std::cout << "home: " << s.homing_message() << "\n";
      return 0;
    }
    if (std::chrono::steady_clock::now() > give_up) {
      std::cerr << "archi-ctl: homing not finished after " << timeout
                << " s: " << s.homing_message() << "\n";
      return kRefused;
    }
    std::this_thread::sleep_for(20ms);
  }
}

int cmd_wait(archi::CoreClient& core, const std::vector<std::string>& args) {
  double timeout = 60.0;
  po::options_description d("wait");
  d.add_options()("timeout", po::value(&timeout), "s");
  parse(args, d);
  return archi::ctl::wait_for_rest(core, timeout);
}

/// Streams every tick of telemetry to the CSV file as it comes (see CsvRecorder): a core
/// lost mid-recording leaves the file with everything received up to the loss, then exit 3.
int cmd_record(archi::CoreClient& core, const std::vector<std::string>& args) {
  double seconds = 0.0;
  std::string csv;
  po::options_description d("record");
  d.add_options()("seconds", po::value(&seconds)->required(), "s")(
      "csv", po::value(&csv)->required(), "file");
  parse(args, d);
  if (!(seconds >= 0.0) || !std::isfinite(seconds))
    throw Usage("--seconds must be a non-negative number");
  std::optional<archi::CsvRecorder> file;
  try {
    file.emplace(csv);
  } catch (const archi::RecordError& e) {
    throw Usage(e.what());  // an unusable --csv, as before: exit 2
  }
  archi::CsvRecorder& recorder = *file;
  core.skip_telemetry();
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    recorder.drain(core);
    if (!core.core_alive()) {
      recorder.drain_all(core);  // what the core published before it went is still mapped
      std::cout << "recorded " << recorder.summary(core) << " before the core was lost\n";
      throw CoreLost("core lost while recording (no heartbeat from it, or its process ended); " +
                     csv + " keeps every sample received up to the loss");
    }
    std::this_thread::sleep_for(20ms);  // the ring holds 4 s: each read takes about 40 samples
  }
  recorder.drain(core);
  recorder.sync();
  std::cout << "recorded " << recorder.summary(core) << "\n";
  return 0;
}

/// 1..6 for "G54".."G59", kG92Shift for "G92" (either case); Usage otherwise.
int parse_work_system(const std::string& text, bool g92_allowed) {
  std::string upper = text;
  std::transform(upper.begin(), upper.end(), upper.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  for (int s = 1; s <= archi::kWorkSystems; ++s)
    if (upper == archi::work_system_name(s)) return s;
  if (g92_allowed && upper == "G92") return archi::kG92Shift;
  throw Usage("'" + text + "' is not a work system: write G54 to G59" +
              (g92_allowed ? std::string(" or G92") : std::string()));
}

int cmd_offset(archi::CoreClient& core, const std::vector<std::string>& args) {
  std::string system, set, select;
  po::options_description d("offset");
  d.add_options()("system", po::value(&system), "G54..G59 or G92")(
      "set", po::value(&set), "x,y,theta: metres, metres, degrees")(
      "here", "the current pose becomes the zero")("select", po::value(&select), "G54..G59");
  po::positional_options_description positional;
  positional.add("system", 1);
  const auto vm = parse(args, d, &positional);
  const bool here = vm.count("here") > 0;
  const int actions = (set.empty() ? 0 : 1) + (here ? 1 : 0) + (select.empty() ? 0 : 1);
  if (actions > 1) throw Usage("offset: give one of --set, --here and --select");
  if (!select.empty()) {
    if (!system.empty()) throw Usage("offset --select G5x takes no other system");
    const int s = parse_work_system(select, false);
    return report(core.select_work_offset(s), "offset");
  }
  if (actions == 0) {
    if (!system.empty()) throw Usage("offset " + system + ": add --set x,y,theta or --here");
    archi::print_work_offsets(std::cout, core.status());
    return 0;
  }
  if (system.empty()) throw Usage("offset: name the work system, for example offset G55 --here");
  const int s = parse_work_system(system, true);
  archi::Pose value;
  if (here) {
    const archi::StatusSnapshot status = core.status();
    value = archi::touch_off(status.work_offsets, s, archi::from_wire(status.pose));
  } else {
    try {
      value = archi::parse_pose_text(set, "--set");
    } catch (const std::invalid_argument& e) {
      throw Usage(e.what());
    }
  }
  return report(core.set_work_offset(s, value), "offset");
}

int cmd_ping(archi::CoreClient& core, const std::vector<std::string>& args) {
  int count = 1000;
  po::options_description d("ping");
  d.add_options()("count", po::value(&count), "round trips");
  parse(args, d);
  if (count < 1) throw Usage("--count must be at least 1");
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const archi::CommandReply r = core.ping();
    const auto t1 = std::chrono::steady_clock::now();
    if (!r.accepted) return report(r, "ping");
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    std::this_thread::sleep_for(std::chrono::microseconds(1000 + (i * 137) % 500));  // off the grid
  }
  std::sort(us.begin(), us.end());
  auto at = [&](double p) {
    return us[std::min(us.size() - 1,
                       static_cast<std::size_t>(p * static_cast<double>(us.size())))];
  };
  std::cout << std::fixed << std::setprecision(1) << "ping: " << count << " round trips, p50 "
            << at(0.5) << " p99 " << at(0.99) << " p99.9 " << at(0.999) << " max " << us.back()
            << " us\n";
  return 0;
}

int dispatch(archi::CoreClient& core, const std::string& command,
             const std::vector<std::string>& args) {
  auto no_options = [&](const char* name) {
    if (!args.empty()) throw Usage(std::string(name) + " takes no options");
  };
  if (command == "status") return cmd_status(core, args);
  if (command == "enable") return no_options("enable"), report(core.enable(), "enable");
  if (command == "disable") return no_options("disable"), report(core.disable(), "disable");
  if (command == "estop") return no_options("estop"), report(core.estop(), "estop");
  if (command == "reset") return no_options("reset"), report(core.reset(), "reset");
  if (command == "stop") return no_options("stop"), report(core.stop_program(), "stop");
  if (command == "strategy") return cmd_strategy(core, args);
  if (command == "move") return cmd_move(core, args);
  if (command == "run") return cmd_run(core, args);
  if (command == "jog") return cmd_jog(core, args);
  if (command == "wait") return cmd_wait(core, args);
  if (command == "home") return cmd_home(core, args);
  if (command == "record") return cmd_record(core, args);
  if (command == "ping") return cmd_ping(core, args);
  if (command == "offset") return cmd_offset(core, args);
  throw Usage("unknown command '" + command + "'");
}

}  // namespace

int main(int argc, char** argv) {
  std::string shm_name = archi::kDefaultShmName;
  std::string command;
  std::vector<std::string> rest;
  try {
    po::options_description global("global");
    global.add_options()("help,h", "")("shm-name", po::value(&shm_name), "")(
        "command", po::value(&command), "")("args", po::value<std::vector<std::string>>(), "");
    po::positional_options_description positional;
    positional.add("command", 1).add("args", -1);
    po::variables_map vm;
    po::parsed_options parsed = po::command_line_parser(argc, argv)
                                    .options(global)
                                    .positional(positional)
                                    .allow_unregistered()
                                    .run();
    po::store(parsed, vm);
    po::notify(vm);
    if (vm.count("help") || command.empty()) {
      std::cout << kUsageText;
      return command.empty() && !vm.count("help") ? kUsage : 0;
    }
    rest = po::collect_unrecognized(parsed.options, po::include_positional);
    rest.erase(rest.begin());  // the command itself
  } catch (const po::error& e) {
    std::cerr << "archi-ctl: " << e.what() << "\n" << kUsageText;
    return kUsage;
  }
  try {
    archi::CoreClient core = archi::CoreClient::connect(shm_name);
    const int rc = dispatch(core, command, rest);
    // archi-ctl commands are one-shot: a motion still running when one returns (move
    // --no-wait, or a strategy sent during a move) was meant to go on. Only a killed
    // archi-ctl leaves it unwatched, and the core stops it as a lost console.
    core.detach(archi::Detach::let_motion_finish);
    return rc;
  } catch (const Usage& e) {
    std::cerr << "archi-ctl: " << e.what() << "\n" << kUsageText;
    return kUsage;
  } catch (const archi::RecordError& e) {
    std::cerr << "archi-ctl: " << e.what() << "\n";
    return kRefused;
  } catch (const archi::ConfigError& e) {
    std::cerr << "archi-ctl: " << e.what() << "\n";
    return kUsage;
  } catch (const CoreLost& e) {
    std::cerr << "archi-ctl: " << e.what() << "\n";
    return kCoreLost;
  } catch (const archi::ProtocolError& e) {
    std::cerr << "archi-ctl: " << e.what() << "\n";
    return kCoreLost;
  }
}
