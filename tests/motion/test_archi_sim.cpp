// archi-sim as an operator runs it: the paper's table as JSON, a refused move, the CSV.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <regex>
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

// The number after "key": in the object of `strategy`.
double figure(const std::string& json, const std::string& strategy, const std::string& key) {
  const std::regex re("\"" + strategy + "\": \\{[^}]*\"" + key + "\": ([-0-9.eE+]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re))
    ADD_FAILURE() << strategy << "." << key << " not in " << json;
  return m.empty() ? 0.0 : std::stod(m[1]);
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
  EXPECT_NE(o.text.find("\"feed\": \"time-optimal\""), std::string::npos) << o.text;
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

TEST(ArchiSim, WritesEveryTickToTheCsv) {
  const std::string file = std::string(ARCHI_BINARY_DIR) + "/archi_sim_test.csv";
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
