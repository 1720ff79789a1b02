// `archi-ctl move --fastest` and `archi-ctl run --feed time-optimal` against a real core on weak
// drives (100 N): the paper's move as fast as the drives allow under each strategy, accepted by
// the core's plan check, run within the force limit without saturating, and faster under the
// minimum infinity norm at the same limit (the paper's "higher accelerations" as a cycle time);
// a program whose F the drives cannot follow runs at the time-optimal feed. Each test prints
// what it measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <thread>

#include "reliability_harness.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;
using test::connect_when_up;
using test::holding;
using test::record_motion;
using test::start_core;
using test::unique_shm_name;
using test::wait_status;

constexpr double kPeriod = 0.0005;  ///< s, the core's tick
constexpr double kLimit = 100.0;    ///< N per drive

struct Measured {
  double duration = 0.0;  ///< s in state moving
  double peak = 0.0;      ///< largest |F_i| written (N)
  int saturated = 0;      ///< ticks whose forces were scaled to the limit
  std::string reply;
};

/// Runs `archi-ctl move --fastest` to the paper's end under `strategy`, from its start.
Measured fastest_paper_move(const std::string& shm, const std::string& config, CoreClient& watcher,
                            const std::string& strategy) {
  EXPECT_EQ(test::ctl(shm, {"strategy", strategy}).first, 0);
  EXPECT_EQ(test::ctl(shm, {"move", "--to", "0.95,-0.5,90", "--duration", "1.5"}).first, 0);
  EXPECT_TRUE(wait_status(watcher, 2s, holding));
  std::pair<int, std::string> moved;
  const auto samples = record_motion(watcher, 5s, [&] {
    moved = test::ctl(shm, {"move", "--to", "1.35,-0.65,0", "--fastest", "--config", config});
  });
  EXPECT_EQ(moved.first, 0) << moved.second;
  Measured m;
  m.reply = moved.second;
  for (const TelemetrySample& s : samples) {
    if (s.state != CoreState::moving) continue;
    m.duration += kPeriod;
    for (const double f : s.drive_force) m.peak = std::max(m.peak, std::abs(f));
    m.saturated += (s.flags & kSaturated) != 0 ? 1 : 0;
  }
  return m;
}

TEST(FastestMove, OnWeakDrivesTheInfinityNormRunsThePapersMoveFastestWithinTheLimit) {
  const test::TempConfig weak("[drives]\nforce_limit_N = 100.0\n");
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", weak.path()});
  CoreClient watcher = connect_when_up(shm);
  ASSERT_EQ(test::ctl(shm, {"enable"}).first, 0);
  const Measured euclidean = fastest_paper_move(shm, weak.path(), watcher, "euclidean");
  const Measured infinity = fastest_paper_move(shm, weak.path(), watcher, "infinity");
  const Measured two_arm = fastest_paper_move(shm, weak.path(), watcher, "two-arm");
  for (const Measured* m : {&two_arm, &euclidean, &infinity}) {
    std::cout << "[measured] " << m->duration << " s moving, peak " << m->peak << " N, "
              << m->saturated << " saturated ticks: " << m->reply;
    EXPECT_GT(m->duration, 0.3);
    EXPECT_LE(m->peak, kLimit);
    EXPECT_GE(m->peak, 0.85 * kLimit) << "the fastest move uses the drives";
    EXPECT_EQ(m->saturated, 0);
    EXPECT_NE(m->reply.find("at rest"), std::string::npos) << m->reply;
  }
  // Measured: 0.4769 / 0.4646 / 0.4326 s planned (two-arm / Euclidean / infinity).
  EXPECT_LT(infinity.duration, 0.96 * euclidean.duration);
  EXPECT_LT(infinity.duration, 0.96 * two_arm.duration);
  const StatusSnapshot st = watcher.status();
  EXPECT_EQ(st.fault, FaultCode::none) << st.fault_message();
}

// A program whose F asks more than 100 N drives give: refused at its line at its programmed
// feed, run to its end at the time-optimal feed within the force limit.
TEST(FastestMove, ArchiCtlRunsAProgramItsFeedCannotRunAtTheTimeOptimalFeed) {
  const test::TempConfig weak("[drives]\nforce_limit_N = 100.0\n");
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", weak.path()});
  CoreClient watcher = connect_when_up(shm);
  ASSERT_EQ(test::ctl(shm, {"enable"}).first, 0);
  ASSERT_TRUE(wait_status(watcher, 2s, holding));
  const std::string program = std::string(ARCHI_SOURCE_DIR "/resources/programs/paper-move.ngc");
  const auto [programmed, why] = test::ctl(shm, {"run", program, "--config", weak.path()});
  EXPECT_EQ(programmed, 1) << why;
  EXPECT_NE(why.find("drive force"), std::string::npos) << why;
  EXPECT_NE(why.find("line 15"), std::string::npos) << why;
  std::pair<int, std::string> ran;
  const auto samples = record_motion(watcher, 8s, [&] {
    ran = test::ctl(shm, {"run", program, "--config", weak.path(), "--feed", "time-optimal"});
  });
  EXPECT_EQ(ran.first, 0) << ran.second;
  EXPECT_NE(ran.second.find("program done"), std::string::npos) << ran.second;
  double peak = 0.0;
  int saturated = 0;
  for (const TelemetrySample& s : samples) {
    for (const double f : s.drive_force) peak = std::max(peak, std::abs(f));
    saturated += (s.flags & kSaturated) != 0 ? 1 : 0;
  }
  std::cout << "[measured] paper-move.ngc at the time-optimal feed on 100 N drives: peak " << peak
            << " N, " << saturated << " saturated ticks: " << ran.second;
  EXPECT_LE(peak, kLimit);
  EXPECT_GE(peak, 0.85 * kLimit);
  EXPECT_EQ(saturated, 0);
}

TEST(FastestMove, ATargetNoMotionCanReachIsRefusedAndNothingMoves) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {});
  CoreClient watcher = connect_when_up(shm);
  ASSERT_EQ(test::ctl(shm, {"enable"}).first, 0);
  ASSERT_TRUE(wait_status(watcher, 2s, holding));
  const Vec3 before = watcher.status().setpoint;
  const auto [rc, out] = test::ctl(shm, {"move", "--to", "5,-0.5,90", "--fastest"});
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("move --fastest"), std::string::npos) << out;
  EXPECT_EQ(watcher.status().setpoint, before);
  EXPECT_EQ(watcher.status().state, CoreState::enabled);
  const auto [both, usage] =
      test::ctl(shm, {"move", "--to", "1.35,-0.65,0", "--fastest", "--duration", "1"});
  EXPECT_EQ(both, 2) << usage;
}

}  // namespace
}  // namespace archi
