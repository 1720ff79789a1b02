// archi-ctl run against a real archi-rtcore on the simulated plant: a program runs to its end
// pose (exit 0, a line at the start and one at the end when the output is not a terminal);
// from a chosen line it ends where the whole program ends; a program too fast for weak drives
// is refused naming its line (exit 1) and nothing moves; Ctrl-C stops along the path, at rest
// and without a fault (exit 130); at 50 % feed it takes twice as long; a core lost mid-run is
// exit 3; the CAM contour example runs. Each core starts at the safe
// pose (0.95 m, -0.5 m, 90°).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include "process_harness.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;
using test::connect_when_up;
using test::ctl;
using test::start_core;
using test::TempFile;
using test::unique_shm_name;
using test::wait_status;

// From the safe pose; the last line is incremental, so the end depends on every line before.
constexpr const char* kShortProgram =
    "%\n"
    "G17 G21 G90\n"               // 2
    "N10 G0 X1000 Y-520 C60\n"    // 3
    "N20 G1 X1050 F6000\n"        // 4
    "N30 G91 G3 X20 Y0 I10 J0\n"  // 5: incremental arc, centre from its start
    "N40 G1 X30 Y-40 C-60\n"      // 6: still G91
    "N50 M2\n"
    "%\n";
const Pose kShortProgramEnd(1.100, -0.560, 0.0);

double pose_error(const StatusSnapshot& s, const Pose& p) {
  return (from_wire(s.setpoint) - p).norm();
}

std::size_t lines_in(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(CtlRun, AProgramRunsToItsEndPose) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm);
  CoreClient watcher = connect_when_up(shm);
  ASSERT_EQ(ctl(shm, {"enable"}).first, 0);
  const TempFile program(kShortProgram, ".ngc");
  const auto [rc, out] = ctl(shm, {"run", program.path()});
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("running " + program.path()), std::string::npos) << out;
  EXPECT_NE(out.find("program done"), std::string::npos) << out;
  EXPECT_EQ(lines_in(out), 2u) << "not a terminal: one line at the start, one at the end\n" << out;
  EXPECT_EQ(out.find('\x1b'), std::string::npos) << "no terminal control codes in a file";
  const StatusSnapshot s = watcher.status();
  EXPECT_EQ(s.state, CoreState::enabled);
  EXPECT_EQ(s.fault, FaultCode::none);
  EXPECT_LT(pose_error(s, kShortProgramEnd), 1e-9);
  EXPECT_LT((from_wire(s.pose) - kShortProgramEnd).norm(), 1e-4) << "measured at the end";
}

TEST(CtlRun, FromALineEndsWhereTheWholeProgramEnds) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm);
  CoreClient watcher = connect_when_up(shm);
  ASSERT_EQ(ctl(shm, {"enable"}).first, 0);
  const TempFile program(kShortProgram, ".ngc");
  // From the incremental arc: a G0 to where line 4 ends (X1050 Y-520 C60), then lines 5 and 6.
  const auto [rc, out] = ctl(shm, {"run", program.path(), "--from-line", "5"});
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("from line 5: "), std::string::npos) << out;
  const StatusSnapshot s = watcher.status();
  EXPECT_EQ(s.fault, FaultCode::none);
  EXPECT_LT(pose_error(s, kShortProgramEnd), 1e-9);
  // A comment line is refused before anything is loaded, naming the line to choose instead.
  const auto [comment_rc, comment_out] = ctl(shm, {"run", program.path(), "--from-line", "1"});
  EXPECT_EQ(comment_rc, 1) << comment_out;
  EXPECT_NE(comment_out.find("next line that moves is line 3"), std::string::npos) << comment_out;
}

TEST(CtlRun, AProgramTooFastForTheDrivesIsRefusedNamingItsLine) {
  const TempFile weak("[drives]\nforce_limit_N = 60.0\n", ".toml");
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", weak.path()});
  CoreClient watcher = connect_when_up(shm);
  ASSERT_EQ(ctl(shm, {"enable"}).first, 0);
  const TempFile program(
      "G17 G21 G90 G61           (exact stop: F the peak of each move's own law)\n"
      "G1 X960 F600              (slow: within the weak drives)\n"
      "G1 X1350 Y-650 C0 F96120  (the paper's move in 400 ms: about 110 N)\n"
      "M2\n",
      ".ngc");
  const StatusSnapshot before = watcher.status();
  const auto [rc, out] = ctl(shm, {"run", program.path()});
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("refused"), std::string::npos) << out;
  EXPECT_NE(out.find("line 3 [G1 X1350 Y-650 C0 F96120"), std::string::npos) << out;
  EXPECT_NE(out.find("limit 60 N"), std::string::npos) << out;
  const StatusSnapshot after = watcher.status();
  EXPECT_EQ(after.state, CoreState::enabled);
  EXPECT_LT((from_wire(after.setpoint) - from_wire(before.setpoint)).norm(), 1e-12)
      << "nothing moved";
}

TEST(CtlRun, CtrlCStopsAlongThePathAtRestWithoutAFault) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm);
  CoreClient watcher = connect_when_up(shm);
  ASSERT_EQ(ctl(shm, {"enable"}).first, 0);
  // 300 mm along y = -500 at 20 mm/s peak: 22.5 s, stopped long before its end.
  const TempFile program("G17 G21 G90\nG1 X1250 F1200\nM2\n", ".ngc");
  const StatusSnapshot before = watcher.status();
  test::Process run(test::binary("archi-ctl"), {"--shm-name", shm, "run", program.path()});
  ASSERT_TRUE(wait_status(watcher, 5s, [](const StatusSnapshot& s) {
    return s.state == CoreState::moving && s.setpoint[0] > 0.955;
  })) << run.output();
  run.kill(SIGINT);
  const std::optional<int> rc = run.wait(5s);
  ASSERT_TRUE(rc) << "archi-ctl still running 5 s after Ctrl-C\n" << run.output();
  EXPECT_EQ(*rc, 130) << run.output();
  EXPECT_NE(run.output().find("interrupted at line 2 [G1 X1250 F1200]"), std::string::npos)
      << run.output();
  const StatusSnapshot s = watcher.status();
  EXPECT_EQ(s.state, CoreState::enabled);
  EXPECT_EQ(s.fault, FaultCode::none);
  EXPECT_TRUE(test::holding(s));
  EXPECT_EQ(s.program, ProgramState::ready) << "the program stays loaded";
  EXPECT_LT(s.setpoint[0], 1.0) << "stopped long before the end";
  EXPECT_NEAR(s.setpoint[1], before.setpoint[1], 1e-9) << "on the path";
  EXPECT_NEAR(s.setpoint[2], before.setpoint[2], 1e-9) << "on the path";
  std::cout << "[measured] Ctrl-C during archi-ctl run: at rest at x " << s.setpoint[0]
            << " m, exit " << *rc << "\n";
}

/// The number after `before` in `text`, or NaN.
double number_after(const std::string& text, const std::string& before) {
  const auto at = text.find(before);
  return at == std::string::npos ? std::nan("") : std::atof(text.c_str() + at + before.size());
}

TEST(CtlRun, AtHalfFeedTheProgramTakesTwiceItsTimeAt150PercentTwoThirds) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm);
  CoreClient watcher = connect_when_up(shm);
  ASSERT_EQ(ctl(shm, {"enable"}).first, 0);
  const TempFile program(kShortProgram, ".ngc");
  const auto [rc, out] = ctl(shm, {"run", program.path(), "--feed-override", "50"});
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("feed override 50.0 %"), std::string::npos) << out;
  EXPECT_DOUBLE_EQ(watcher.status().feed_override, 0.5);
  const double planned = number_after(out, " segments, ");
  const double took = number_after(out, "program done in ");
  EXPECT_GT(took, 1.9 * planned) << out;
  EXPECT_LT(took, 2.0 * planned + 0.5) << out;
  EXPECT_LT(pose_error(watcher.status(), kShortProgramEnd), 1e-9);
  // At 150 %, granted (the program is far from the drive limits): two thirds of its time.
  // (Its G0 now starts from the end of the last run: a plan of its own.)
  const auto [rc_fast, out_fast] = ctl(shm, {"run", program.path(), "--feed-override", "150"});
  EXPECT_EQ(rc_fast, 0) << out_fast;
  EXPECT_EQ(out_fast.find("run at "), std::string::npos) << out_fast;
  EXPECT_DOUBLE_EQ(watcher.status().feed_limit, 1.5);
  const double planned_fast = number_after(out_fast, " segments, ");
  const double took_fast = number_after(out_fast, "program done in ");
  EXPECT_LT(took_fast, planned_fast / 1.5 + 0.3) << out_fast;
  EXPECT_GT(took_fast, planned_fast / 1.5 - 0.1) << out_fast;
  // Above what the core runs: a usage error, nothing sent.
  EXPECT_EQ(ctl(shm, {"run", program.path(), "--feed-override", "151"}).first, 2);
  std::cout << "[measured] archi-ctl run at 50 %: " << took << " s, at 150 %: " << took_fast
            << " s, for " << planned << " and " << planned_fast << " s planned\n";
}

TEST(CtlRun, LosingTheCoreMidRunExits3) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm);
  CoreClient watcher = connect_when_up(shm);
  ASSERT_EQ(ctl(shm, {"enable"}).first, 0);
  const TempFile program("G17 G21 G90\nG1 X1250 F1200\nM2\n", ".ngc");
  test::Process run(test::binary("archi-ctl"), {"--shm-name", shm, "run", program.path()});
  ASSERT_TRUE(wait_status(watcher, 5s, [](const StatusSnapshot& s) {
    return s.state == CoreState::moving && s.setpoint[0] > 0.955;
  })) << run.output();
  core->kill(SIGKILL);
  const std::optional<int> rc = run.wait(5s);
  ASSERT_TRUE(rc) << "archi-ctl still running 5 s after the core was killed\n" << run.output();
  EXPECT_EQ(*rc, 3) << run.output();
  EXPECT_NE(run.output().find("core lost while running the program at line 2"), std::string::npos)
      << run.output();
}

TEST(CtlRun, TheCamContourExampleRuns) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm);
  CoreClient watcher = connect_when_up(shm);
  ASSERT_EQ(ctl(shm, {"enable"}).first, 0);
  const auto t0 = std::chrono::steady_clock::now();
  const auto [rc, out] =
      ctl(shm, {"run", std::string(ARCHI_SOURCE_DIR "/resources/programs/cam-contour.ngc")});
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rc, 0) << out;
  const StatusSnapshot s = watcher.status();
  EXPECT_EQ(s.fault, FaultCode::none);
  EXPECT_LT(pose_error(s, Pose(1.15, -0.55, 0.0)), 1e-9);
  std::cout << "[measured] archi-ctl run cam-contour.ngc: " << elapsed << " s\n" << out;
}

}  // namespace
}  // namespace archi
