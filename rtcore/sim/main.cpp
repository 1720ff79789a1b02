// archi-sim: runs a move or a G-code program against the simulated plant under each
// force-distribution strategy and prints the paper's comparison (Marquet et al., DETC 2002,
// IV.3). Parses and prints only; the run itself is archi/motion/simulation.hpp.
#include <boost/program_options.hpp>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "archi/config/machine_config.hpp"
#include "archi/model/pose_text.hpp"
#include "archi/motion/fastest_motion.hpp"
#include "archi/motion/simulation.hpp"
#include "archi/program/fastest_program.hpp"
#include "archi/program/parse_program.hpp"
#include "archi/program/plan_within_limits.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/time_optimal_feed.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace archi;

namespace {

// The paper's experiment (IV.3) and what it reports.
constexpr double kPaperForce[kStrategies] = {152.0, 141.0, 120.0};  // two-arm, euclidean, infinity

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

Pose parse_pose(const std::string& text, const char* option) {
  try {
    return parse_pose_text(text, std::string("--") + option);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

struct Run {
  Strategy strategy;
  SimulationResult result;
  /// s: the motion's duration (planned under this strategy when time-optimal, or for a
  /// program whose lines had to be slowed for the drives)
  double cycle_time = 0.0;
  std::size_t lines_slowed = 0;  ///< a program's lines given a lower F for this strategy
};

/// What runs: one move, or a program planned for each strategy.
struct Motion {
  Segment move;                      ///< the move, or the program's first segment
  std::optional<fs::path> program;   ///< the G-code file
  std::size_t program_segments = 0;  ///< segments of the program at its programmed feed
  double program_duration = 0.0;     ///< s, at its programmed feed
};

std::string pose_deg(const Pose& x) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.3f m, %.3f m, %.1f°)", x.x(), x.y(), degrees(x.z()));
  return buf;
}

const Run* find_run(const std::vector<Run>& runs, Strategy s) {
  for (const Run& r : runs)
    if (r.strategy == s) return &r;
  return nullptr;
}

std::optional<double> ratio_to_euclidean(const std::vector<Run>& runs, const Run& r) {
  const Run* e = find_run(runs, Strategy::min_euclidean);
  if (!e || !(e->result.peaks.max_drive_force > 0.0)) return std::nullopt;
  return r.result.peaks.max_drive_force / e->result.peaks.max_drive_force;
}

void print_table(const std::vector<Run>& runs, const Motion& motion, bool paper, bool time_optimal,
                 const std::string& config_name, const MachineConfig& cfg) {
  const Segment& move = motion.move;
  if (motion.program)
    std::printf(
        "ARCHI simulated plant: program %s (%zu segments, %.3f s at its feed) from %s, "
        "config %s\n",
        motion.program->string().c_str(), motion.program_segments, motion.program_duration,
        pose_deg(move.start).c_str(), config_name.c_str());
  else if (time_optimal)
    std::printf("ARCHI simulated plant: time-optimal move %s -> %s, config %s\n",
                pose_deg(move.start).c_str(), pose_deg(move.end).c_str(), config_name.c_str());
  else
    std::printf("ARCHI simulated plant: %.0f ms %s move %s -> %s, config %s\n", move.duration * 1e3,
                move.profile == Profile::quintic ? "quintic" : "sine-ramp",
                pose_deg(move.start).c_str(), pose_deg(move.end).c_str(), config_name.c_str());
  std::printf("control %.0f µs, feed-forward %s, kp = [%g, %g, %g], kd = [%g, %g, %g]\n\n",
              cfg.control.period * 1e6, cfg.control.feedforward ? "on" : "off", cfg.control.kp[0],
              cfg.control.kp[1], cfg.control.kp[2], cfg.control.kd[0], cfg.control.kd[1],
              cfg.control.kd[2]);
  std::printf("%-10s %10s %7s %11s %11s %11s %10s %13s %13s %11s\n", "strategy", "max F (N)",
              "ratio", "err x (mm)", "err y (mm)", "err θ (°)", "drive m/s", "nacelle m/s",
              "accel m/s²", "rot rev/s");
  for (const Run& r : runs) {
    const SimulationPeaks& p = r.result.peaks;
    const auto ratio = ratio_to_euclidean(runs, r);
    char ratio_text[16] = "-";
    if (ratio) std::snprintf(ratio_text, sizeof ratio_text, "%.3f", *ratio);
    std::printf("%-10s %10.1f %7s %11.3f %11.3f %11.3f %10.2f %13.2f %13.1f %11.2f\n",
                std::string(strategy_name(r.strategy)).c_str(), p.max_drive_force, ratio_text,
                p.max_error.x() * 1e3, p.max_error.y() * 1e3, degrees(p.max_error.z()),
                p.peak_drive_speed, p.peak_nacelle_speed, p.peak_nacelle_acceleration,
                p.peak_angular_speed / (2.0 * kPi));
  }
  if (paper) {
    std::printf("\npaper (IV.3): ");
    for (int i = 0; i < kStrategies; ++i)
      std::printf("%s %.0f N (%.2f)%s",
                  std::string(strategy_name(static_cast<Strategy>(i))).c_str(), kPaperForce[i],
                  kPaperForce[i] / kPaperForce[1], i + 1 < kStrategies ? ", " : "\n");
    std::printf(
        "              errors < 2.5 mm on x, y and < 0.5° on θ; drive speed above 2 m/s;\n"
        "              nacelle 1.5 m/s on x, 2 g (19.6 m/s²), rotation \"close to 2 rev/s\"\n"
        "              (a quarter turn in 0.4 s peaks at 0.94 rev/s with this law).\n"
        "              Absolute forces depend on masses and friction the paper does not\n"
        "              give: compare the ratios.\n");
  }
  std::printf(
      "\nerr: the controller's view, x_d − the pose its encoders give; the plant's true "
      "nacelle against x_d:");
  for (const Run& r : runs) {
    const Pose& e = r.result.peaks.max_true_error;
    std::printf(" %s %.3f mm, %.3f mm, %.3f°", std::string(strategy_name(r.strategy)).c_str(),
                e.x() * 1e3, e.y() * 1e3, degrees(e.z()));
  }
  std::printf(
      "\nmax F: largest |F_i| written to the drives (friction feed-forward included); "
      "the distribution alone:");
  for (const Run& r : runs)
    std::printf(" %s %.1f N", std::string(strategy_name(r.strategy)).c_str(),
                r.result.peaks.max_distributed_force);
  std::printf("\ncycle time:");
  for (const Run& r : runs)
    std::printf(" %s %.4f s", std::string(strategy_name(r.strategy)).c_str(), r.cycle_time);
  std::printf("\n");
  if (motion.program) {
    std::printf("lines slowed for the drives:");
    for (const Run& r : runs)
      std::printf(" %s %zu", std::string(strategy_name(r.strategy)).c_str(), r.lines_slowed);
    std::printf("\n");
  }
  for (const Run& r : runs) {
    if (r.result.peaks.saturated_ticks > 0)
      std::printf("warning: %s saturated the drive force limit on %d ticks\n",
                  std::string(strategy_name(r.strategy)).c_str(), r.result.peaks.saturated_ticks);
    if (r.result.plant_faults != 0)
      std::printf(
          "warning: %s: the plant reported faults 0x%x (a drive beyond its stroke or out "
          "of reach)\n",
          std::string(strategy_name(r.strategy)).c_str(), r.result.plant_faults);
  }
}

void print_json(const std::vector<Run>& runs, const Motion& motion, bool time_optimal,
                const std::string& config_name) {
  using nlohmann::json;
  auto pose = [](const Pose& x) { return json::array({x.x(), x.y(), degrees(x.z())}); };
  const Segment& move = motion.move;
  json out;
  const char* feed = time_optimal ? "time-optimal" : "programmed";
  if (motion.program)
    out["program"] = {{"file", motion.program->string()},
                      {"from", pose(move.start)},
                      {"segments", motion.program_segments},
                      {"duration_s", motion.program_duration},
                      {"feed", feed}};
  else
    out["move"] = {{"from", pose(move.start)},
                   {"to", pose(move.end)},
                   {"duration_s", move.duration},
                   {"profile", move.profile == Profile::quintic ? "quintic" : "sine-ramp"},
                   {"feed", feed}};
  out["config"] = config_name;
  json& strategies = out["strategies"] = json::object();
  for (const Run& r : runs) {
    const SimulationPeaks& p = r.result.peaks;
    const auto ratio = ratio_to_euclidean(runs, r);
    json& j = strategies[std::string(strategy_name(r.strategy))];
    j = {{"cycle_time_s", r.cycle_time},
         {"max_drive_force_N", p.max_drive_force},
         {"ratio_to_euclidean", ratio ? json(*ratio) : json(nullptr)},
         {"max_distributed_force_N", p.max_distributed_force},
         {"max_error_x_mm", p.max_error.x() * 1e3},
         {"max_error_y_mm", p.max_error.y() * 1e3},
         {"max_error_theta_deg", degrees(p.max_error.z())},
         {"max_true_error_x_mm", p.max_true_error.x() * 1e3},
         {"max_true_error_y_mm", p.max_true_error.y() * 1e3},
         {"max_true_error_theta_deg", degrees(p.max_true_error.z())},
         {"peak_drive_speed_mps", p.peak_drive_speed},
         {"peak_nacelle_speed_mps", p.peak_nacelle_speed},
         {"peak_nacelle_accel_mps2", p.peak_nacelle_acceleration},
         {"peak_rotation_rps", p.peak_angular_speed / (2.0 * kPi)},
         {"max_force_step_N", p.max_force_step},
         {"saturated_ticks", p.saturated_ticks},
         {"plant_faults", r.result.plant_faults}};
    if (motion.program) j["lines_slowed"] = r.lines_slowed;
  }
  std::cout << out.dump() << "\n";
}

void write_csv(const std::vector<Run>& runs, const fs::path& file) {
  std::ofstream out(file);
  if (!out) throw UsageError("--csv " + file.string() + ": cannot be written");
  out << "strategy,t_s,xd_m,yd_m,thetad_deg,x_m,y_m,theta_deg,ex_mm,ey_mm,etheta_deg";
  for (const char* col : {"q", "qd", "F", "Fapplied"})
    for (int i = 1; i <= kDrives; ++i) out << "," << col << i;
  out << ",internal_N,saturated,active_strategy\n";
  out.precision(9);
  for (const Run& r : runs) {
    for (const TickSample& s : r.result.samples) {
      out << strategy_name(r.strategy) << "," << s.time << "," << s.desired.pose.x() << ","
          << s.desired.pose.y() << "," << degrees(s.desired.pose.z()) << "," << s.measured.x()
          << "," << s.measured.y() << "," << degrees(s.measured.z()) << "," << s.error.x() * 1e3
          << "," << s.error.y() * 1e3 << "," << degrees(s.error.z());
      for (const DriveVector* v : {&s.encoders, &s.drive_velocities, &s.command, &s.applied})
        for (int i = 0; i < kDrives; ++i) out << "," << (*v)(i);
      out << "," << s.internal << "," << (s.saturated ? 1 : 0) << "," << strategy_name(s.strategy)
          << "\n";
    }
  }
  if (!out) throw UsageError("--csv " + file.string() + ": write failed (disk full?)");
}

int run(int argc, char** argv) {
  po::options_description opts(
      "archi-sim: a move against the simulated ARCHI plant, per force-distribution strategy.\n"
      "Poses are x,y,θ in metres and degrees.\nOptions");
  opts.add_options()("help,h", "this help")(
      "move", po::value<std::string>()->default_value("paper"),
      "'paper': the paper's 400 ms move (0.95,-0.5,90 -> 1.35,-0.65,0); overridden by --from/--to")(
      "program", po::value<std::string>(),
      "run this G-code program instead of a move, from --from (default the paper's start); "
      "planned for each strategy within the drives' limits as archi-ctl run plans it")(
      "from", po::value<std::string>(), "start pose x,y,θ (m, m, degrees)")(
      "to", po::value<std::string>(), "end pose x,y,θ (m, m, degrees)")(
      "duration", po::value<double>(), "move duration (s); default 0.4")(
      "profile", po::value<std::string>()->default_value("sine-ramp"), "sine-ramp or quintic")(
      "feed", po::value<std::string>(),
      "programmed (the duration) or time-optimal (as fast as the drives allow under each "
      "strategy); default [motion] feed_planning")("strategy",
                                                   po::value<std::string>()->default_value("all"),
                                                   "two-arm, euclidean, infinity or all")(
      "preload", po::value<double>(), "two-arm preload P (N); default from the configuration")(
      "settle", po::value<double>()->default_value(0.1, "0.1"), "time held at the end (s)")(
      "no-feedforward", "PD only: no model feed-forward")(
      "config", po::value<std::string>(), "machine configuration (default resources/archi.toml)")(
      "json", "print the figures as one JSON object")(
      "csv", po::value<std::string>(), "write every tick of every run to this CSV file");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, opts), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  if (vm.count("help")) {
    std::cout << opts << "\n";
    return 0;
  }

  MachineConfig cfg;
  std::string config_name = "compiled defaults";
  std::optional<fs::path> config_file;
  if (vm.count("config"))
    config_file = vm["config"].as<std::string>();
  else
    config_file = find_machine_config(fs::read_symlink("/proc/self/exe"));
  if (config_file) {
    cfg = load_machine_config(*config_file);
    config_name = config_file->string();
  }
  if (vm.count("preload")) {
    const double p = vm["preload"].as<double>();
    if (!(std::abs(p) <= cfg.machine.limits.drive_force))
      throw UsageError("--preload must be within ±" +
                       std::to_string(std::lround(cfg.machine.limits.drive_force)) +
                       " N, the drive force limit");
    cfg.control.preload = p;
  }
  if (vm.count("no-feedforward")) cfg.control.feedforward = false;

  const std::string profile_name = vm["profile"].as<std::string>();
  Profile profile;
  if (profile_name == "sine-ramp")
    profile = Profile::sine_ramp;
  else if (profile_name == "quintic")
    profile = Profile::quintic;
  else
    throw UsageError("--profile '" + profile_name + "': expected sine-ramp or quintic");

  const bool program = vm.count("program") > 0;
  if (program && (vm.count("to") || vm.count("duration") || !vm["profile"].defaulted() ||
                  !vm["move"].defaulted()))
    throw UsageError(
        "--program plans its own motion: give only --from with it, not --move, "
        "--to, --duration or --profile");
  const bool custom = !program && (vm.count("from") || vm.count("to"));
  if (!custom && vm["move"].as<std::string>() != "paper")
    throw UsageError("--move '" + vm["move"].as<std::string>() +
                     "': the only named move is 'paper'; give --from and --to for another");
  if (custom && !(vm.count("from") && vm.count("to")))
    throw UsageError("give both --from and --to");
  const Pose from =
      vm.count("from") ? parse_pose(vm["from"].as<std::string>(), "from") : kPaperMoveStart;
  const Pose to = custom ? parse_pose(vm["to"].as<std::string>(), "to") : kPaperMoveEnd;
  const double duration = vm.count("duration") ? vm["duration"].as<double>() : kPaperMoveDuration;
  const double settle = vm["settle"].as<double>();
  if (!(settle >= 0.0 && settle <= 60.0)) throw UsageError("--settle must be within [0, 60] s");
  Motion motion;
  motion.move = line_segment(from, to, duration, profile);
  const bool paper =
      !program && !custom && duration == kPaperMoveDuration && profile == Profile::sine_ramp;

  std::vector<Strategy> strategies;
  const std::string which = vm["strategy"].as<std::string>();
  if (which == "all") {
    for (int i = 0; i < kStrategies; ++i) strategies.push_back(static_cast<Strategy>(i));
  } else if (const auto s = parse_strategy(which)) {
    strategies.push_back(*s);
  } else {
    throw UsageError("--strategy '" + which + "': expected two-arm, euclidean, infinity or all");
  }

  bool time_optimal = cfg.path.feed_planning == FeedPlanning::time_optimal;
  if (vm.count("feed")) {
    const std::string feed = vm["feed"].as<std::string>();
    if (feed != "programmed" && feed != "time-optimal")
      throw UsageError("--feed '" + feed + "': expected programmed or time-optimal");
    time_optimal = feed == "time-optimal";
  }

  ProgramPlanning planning;
  planning.path = cfg.path;
  std::optional<Program> gcode;
  if (program) {
    motion.program = vm["program"].as<std::string>();
    const ParsedProgram parsed = load_program(*motion.program);
    if (!parsed) {
      std::cerr << "archi-sim: " << motion.program->string() << ": " << to_string(parsed.error())
                << "\n";
      return 1;
    }
    gcode = parsed.value();
    const PlannedProgram at_feed = plan_program(*gcode, from, planning);
    if (!at_feed) {
      std::cerr << "archi-sim: " << motion.program->string() << ": " << to_string(at_feed.error())
                << "\n";
      return 1;
    }
    motion.program_segments = at_feed->segments.size();
    motion.program_duration = at_feed->duration();
  }

  SimulationOptions options;
  options.settle_time = settle;
  options.record = vm.count("csv") > 0;
  std::vector<Run> runs;
  for (Strategy s : strategies) {
    MachineConfig c = cfg;
    c.control.strategy = s;
    // Time-optimal: the move's or the program's path as fast as the drives allow under this
    // strategy. A program at its feed: its lines slowed where this strategy's drives need it.
    std::vector<Segment> segments;
    std::size_t lines_slowed = 0;
    if (gcode && time_optimal) {
      const FastestProgram fastest = fastest_program(*gcode, from, planning, c.machine, c.control);
      if (!fastest.planned || !fastest.verdict.ok) {
        std::cerr << "archi-sim: " << motion.program->string()
                  << " has no time-optimal feed the plan check passes under the "
                  << strategy_name(s) << " strategy: "
                  << (fastest.planned ? fastest.verdict.reason : to_string(fastest.planned.error()))
                  << "\n";
        return 1;
      }
      segments = fastest.planned->segments;
    } else if (gcode) {
      const LimitedPlan limited = plan_within_limits(*gcode, from, planning, c.machine, c.control);
      if (!limited.planned || !limited.verdict.ok) {
        std::cerr << "archi-sim: " << motion.program->string() << " refused under the "
                  << strategy_name(s) << " strategy: "
                  << (limited.planned ? limited.verdict.reason : to_string(limited.planned.error()))
                  << "\n";
        return 1;
      }
      segments = limited.planned->segments;
      lines_slowed = limited.planning.line_feed_scale.size();
    } else if (time_optimal) {
      const FastestMotion fastest =
          fastest_motion(c.machine, c.control, motion.move, c.path.smoothing_time);
      if (!fastest.verdict.ok) {
        std::cerr << "archi-sim: no time-optimal motion passes the plan check under the "
                  << strategy_name(s) << " strategy: " << fastest.verdict.reason << "\n";
        return 1;
      }
      segments = fastest.segments;
    } else {
      segments = {motion.move};
    }
    Run r{s, simulate(c, segments, options), motion_duration(segments), lines_slowed};
    if (!r.result.ran()) {
      std::cerr << "archi-sim: " << (gcode ? "program" : "move") << " refused under the "
                << strategy_name(s) << " strategy: " << r.result.plan.reason << "\n";
      return 1;
    }
    runs.push_back(std::move(r));
  }
  if (vm.count("csv")) write_csv(runs, vm["csv"].as<std::string>());
  if (vm.count("json"))
    print_json(runs, motion, time_optimal, config_name);
  else
    print_table(runs, motion, paper && !time_optimal, time_optimal, config_name, cfg);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "archi-sim: " << e.what() << " (see --help)\n";
  } catch (const ConfigError& e) {
    std::cerr << "archi-sim: " << e.what() << "\n";
  } catch (const PathError& e) {
    std::cerr << "archi-sim: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "archi-sim: " << e.what() << "\n";
  }
  return 2;
}
