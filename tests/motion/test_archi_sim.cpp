// archi-sim as an operator runs it: the paper's table as JSON, a refused move, a program per
// strategy, the CSV.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

struct Output {
  int status = -1;
  std::string text;  // stdout and stderr
};

Output run(const std::string& args) {
  Output out;
  FILE* p = popen((std::string(ARCHI_SIM) + " " + args + " 2>&1").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out.text += buf;
  const int status = pclose(p);
  out.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

// The figure `key` of `strategy` in archi-sim's JSON.
double figure(const std::string& json, const std::string& strategy, const std::string& key) {
  const nlohmann::json j = nlohmann::json::parse(json, nullptr, false);
  if (j.is_discarded() || !j.contains("strategies") || !j["strategies"].contains(strategy) ||
      !j["strategies"][strategy].contains(key) || !j["strategies"][strategy][key].is_number()) {
    ADD_FAILURE() << strategy << "." << key << " not in " << json;
    return 0.0;
  }
  return j["strategies"][strategy][key].get<double>();
}

TEST(ArchiSim, PrintsThePapersComparisonAsJson) {
  const Output o = run("--move paper --strategy all --json");
  ASSERT_EQ(o.status, 0) << o.text;
  const double e = figure(o.text, "euclidean", "max_drive_force_N");
  EXPECT_GT(figure(o.text, "infinity", "max_drive_force_N") / e, 0.80);
  EXPECT_LT(figure(o.text, "infinity", "max_drive_force_N") / e, 0.90);
  EXPECT_GE(figure(o.text, "two-arm", "ratio_to_euclidean"), 1.0);
  for (const char* s : {"two-arm", "euclidean", "infinity"}) {
    EXPECT_LT(figure(o.text, s, "max_error_x_mm"), 2.5);
    EXPECT_LT(figure(o.text, s, "max_error_y_mm"), 2.5);
    EXPECT_LT(figure(o.text, s, "max_error_theta_deg"), 0.5);
    EXPECT_LT(figure(o.text, s, "peak_drive_speed_mps"), 2.5);
    EXPECT_GT(figure(o.text, s, "peak_nacelle_accel_mps2"), 15.0);
  }
}

// --feed time-optimal: the paper's path as fast as the drives allow under each strategy, through
// the plan check and the plant; the minimum infinity norm is the fastest.
TEST(ArchiSim, PlansThePapersPathTimeOptimallyPerStrategy) {
  const Output o = run("--move paper --strategy all --feed time-optimal --json");
  ASSERT_EQ(o.status, 0) << o.text;
  EXPECT_EQ(nlohmann::json::parse(o.text)["move"]["feed"], "time-optimal") << o.text;
  const double inf = figure(o.text, "infinity", "cycle_time_s");
  EXPECT_GT(inf, 0.1);
  EXPECT_LT(inf, 0.4);  // faster than the paper's 400 ms
  EXPECT_LT(inf, figure(o.text, "euclidean", "cycle_time_s"));
  EXPECT_LT(inf, figure(o.text, "two-arm", "cycle_time_s"));
  for (const char* s : {"two-arm", "euclidean", "infinity"}) {
    EXPECT_EQ(figure(o.text, s, "saturated_ticks"), 0.0) << s;
    EXPECT_LE(figure(o.text, s, "max_drive_force_N"), 750.0) << s;
  }
  EXPECT_NEAR(
      figure(run("--move paper --strategy infinity --json").text, "infinity", "cycle_time_s"), 0.4,
      1e-9);
  const Output bad = run("--feed fastest");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.text.find("programmed or time-optimal"), std::string::npos) << bad.text;
}

TEST(ArchiSim, ARefusedMoveExitsWithItsReason) {
  const Output fast = run("--duration 0.3");
  EXPECT_EQ(fast.status, 1);
  EXPECT_NE(fast.text.find("would move at"), std::string::npos) << fast.text;
  const Output outside =
      run("--from 0.95,-0.5,90 --to 1.9,-0.5,0 --duration 0.8 --strategy infinity");
  EXPECT_EQ(outside.status, 1);
  EXPECT_NE(outside.text.find("stroke"), std::string::npos) << outside.text;
  const Output bad = run("--from 0.95,-0.5 --to 1,1,1");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.text.find("2 numbers instead of three; write x,y,theta"), std::string::npos)
      << bad.text;
}

std::string program_file(const char* name) {
  return std::string(ARCHI_SOURCE_DIR "/resources/programs/") + name;
}

// The example program that writes the paper's move (G61, F for 400 ms, dwells around it), run
// from the paper's start: each strategy's figures are those of the paper's move itself, and
// the cycle time is the program's.
TEST(ArchiSim, RunsAProgramPerStrategyAsItsMoveRuns) {
  const Output o = run("--program " + program_file("paper-move.ngc") + " --json");
  ASSERT_EQ(o.status, 0) << o.text;
  const Output move = run("--move paper --json");
  ASSERT_EQ(move.status, 0) << move.text;
  const nlohmann::json j = nlohmann::json::parse(o.text);
  EXPECT_EQ(j["program"]["segments"], 3) << "the G1 and the two dwells; the G0 is of length 0";
  const double duration = j["program"]["duration_s"].get<double>();
  EXPECT_NEAR(duration, 0.5 + 0.4 + 0.5, 1e-6);
  for (const char* s : {"two-arm", "euclidean", "infinity"}) {
    SCOPED_TRACE(s);
    EXPECT_DOUBLE_EQ(figure(o.text, s, "cycle_time_s"), duration);
    EXPECT_EQ(figure(o.text, s, "lines_slowed"), 0.0);
    EXPECT_EQ(figure(o.text, s, "saturated_ticks"), 0.0);
    EXPECT_NEAR(figure(o.text, s, "max_drive_force_N"), figure(move.text, s, "max_drive_force_N"),
                0.02 * figure(move.text, s, "max_drive_force_N"));
    EXPECT_NEAR(figure(o.text, s, "peak_drive_speed_mps"),
                figure(move.text, s, "peak_drive_speed_mps"), 0.01);
  }
  EXPECT_LT(figure(o.text, "infinity", "ratio_to_euclidean"), 0.9);
}

TEST(ArchiSim, AProgramItCannotRunIsRefusedWithItsLine) {
  const std::string file = std::string(ARCHI_BINARY_DIR "/archi_sim_test.ngc");
  {
    std::ofstream out(file);
    out << "G21 G90\nG1 X1100 Y-550 F600\nG1 X1120 Q3\nM2\n";
  }
  const Output malformed = run("--program " + file);
  EXPECT_EQ(malformed.status, 1);
  EXPECT_NE(malformed.text.find("line 3"), std::string::npos) << malformed.text;
  std::remove(file.c_str());
  const Output missing = run("--program /nonexistent/program.ngc");
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.text.find("/nonexistent/program.ngc"), std::string::npos) << missing.text;
  const Output with_to = run("--program " + program_file("paper-move.ngc") + " --to 1,-0.5,0");
  EXPECT_EQ(with_to.status, 2);
  EXPECT_NE(with_to.text.find("give only --from"), std::string::npos) << with_to.text;
}

// A program at the time-optimal feed on 100 N drives, whose F they cannot follow: it runs under
// every strategy, within the limit, and fastest under the minimum infinity norm.
TEST(ArchiSim, AProgramRunsAtTheTimeOptimalFeedFastestUnderInfinity) {
  const std::string config = std::string(ARCHI_BINARY_DIR "/archi_sim_weak.toml");
  {
    std::ofstream out(config);
    out << "[drives]\nforce_limit_N = 100.0\n";
  }
  const Output programmed =
      run("--program " + program_file("paper-move.ngc") + " --config " + config);
  EXPECT_EQ(programmed.status, 1) << programmed.text;
  const Output o = run("--program " + program_file("paper-move.ngc") +
                       " --feed time-optimal --json --config " + config);
  std::remove(config.c_str());
  ASSERT_EQ(o.status, 0) << o.text;
  for (const char* s : {"two-arm", "euclidean", "infinity"}) {
    EXPECT_LE(figure(o.text, s, "max_drive_force_N"), 100.0) << s;
    EXPECT_EQ(figure(o.text, s, "saturated_ticks"), 0.0) << s;
  }
  const double infinity = figure(o.text, "infinity", "cycle_time_s");
  EXPECT_LT(infinity, figure(o.text, "euclidean", "cycle_time_s") - 0.02);
  EXPECT_LT(infinity, figure(o.text, "two-arm", "cycle_time_s") - 0.02);
}

TEST(ArchiSim, WritesEveryTickToTheCsv) {
  const std::string file = std::string(ARCHI_BINARY_DIR "/archi_sim_test.csv");
  const Output o = run("--strategy euclidean --settle 0.05 --csv " + file);
  ASSERT_EQ(o.status, 0) << o.text;
  std::ifstream in(file);
  std::string line;
  int rows = 0;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("strategy,t_s,", 0), 0u) << line;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 901);  // t = 0 to 0.45 s at 2 kHz, both ends
  std::remove(file.c_str());
}

}  // namespace
