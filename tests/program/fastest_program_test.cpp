// fastest_program(): programs at the fastest feed the drives allow, never above the F they ask
// for, checked as the core checks them. References: each line's own F (from the parsed
// program, not the planner), the plan check, the programmed plan's geometry and end pose.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "archi/config/machine_config.hpp"
#include "archi/program/fastest_program.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

const std::filesystem::path kPrograms =
    std::filesystem::path(ARCHI_SOURCE_DIR) / "resources/programs";
const Pose kHome(1.15, -0.55, 0.0);

Program example(const std::string& name) {
  const ParsedProgram parsed = load_program(kPrograms / name);
  EXPECT_TRUE(parsed.ok()) << name;
  return parsed.ok() ? parsed.value() : Program{};
}

// The paper's move as a program (a rapid, dwells, the G1) on 100 N drives: its F asks for
// more than the drives give, so only the time-optimal feed runs it, under every strategy, and
// the minimum infinity norm runs it fastest.
TEST(FastestProgram, ThePapersMoveOnWeakDrivesRunsUnderEveryStrategyAndFastestUnderInfinity) {
  MachineConfig config;
  config.machine.limits.drive_force = 100.0;
  const Program program = example("paper-move.ngc");
  ProgramPlanning planning;
  planning.path = config.path;
  double time[kStrategies];
  for (int strategy = 0; strategy < kStrategies; ++strategy) {
    config.control.strategy = static_cast<Strategy>(strategy);
    const FastestProgram fastest =
        fastest_program(program, kHome, planning, config.machine, config.control);
    SCOPED_TRACE(testing::Message() << "strategy " << strategy);
    ASSERT_TRUE(fastest.planned.ok()) << to_string(fastest.planned.error());
    ASSERT_TRUE(fastest.verdict.ok) << fastest.verdict.reason;
    time[strategy] = fastest.planned->duration();
    std::printf("paper-move.ngc at 100 N, %-9s %.4f s (%.0f %% of the force limit planned)\n",
                std::string(strategy_name(config.control.strategy)).c_str(), time[strategy],
                100.0 * fastest.force_headroom);
    // The dwells stay: two of 0.5 s.
    int dwells = 0;
    for (const Segment& s : fastest.planned->segments)
      dwells += s.start == s.end && std::abs(s.duration - 0.5) < 1e-12 ? 1 : 0;
    EXPECT_EQ(dwells, 2);
    EXPECT_LT((fastest.planned->segments.back().end - Pose(1.35, -0.65, 0.0)).norm(), 1e-12);
  }
  const int inf = static_cast<int>(Strategy::min_infinity);
  EXPECT_LT(time[inf], time[static_cast<int>(Strategy::min_euclidean)] - 0.02);
  EXPECT_LT(time[inf], time[static_cast<int>(Strategy::two_arm)] - 0.02);
}

// A dense CAM contour on the machine's drives: accepted, never faster than the F of its line
// anywhere (sampled along every segment), no slower than at its programmed feed, and ending
// where the programmed plan ends.
TEST(FastestProgram, ACamContourNeverExceedsItsFeedAndIsNoSlowerThanAtItsFeed) {
  const MachineConfig config;
  const Program program = example("cam-contour.ngc");
  ProgramPlanning planning;
  planning.path = config.path;
  const PlannedProgram programmed = plan_program(program, kHome, planning);
  ASSERT_TRUE(programmed.ok());
  const FastestProgram fastest =
      fastest_program(program, kHome, planning, config.machine, config.control);
  ASSERT_TRUE(fastest.planned.ok()) << to_string(fastest.planned.error());
  ASSERT_TRUE(fastest.verdict.ok) << fastest.verdict.reason;
  const std::vector<Segment>& motion = fastest.planned->segments;
  double worst = 0.0;  // the largest speed over its line's F
  for (const Segment& s : motion) {
    const Block* block = program.block_at(s.source_line);
    ASSERT_NE(block, nullptr);
    if (!block->motion || *block->motion == Motion::rapid || !block->feed_mm_per_min) continue;
    const double feed = *block->feed_mm_per_min / 60000.0;
    for (int i = 0; i <= 8; ++i)
      worst = std::max(worst, sample(s, s.duration * i / 8.0).velocity.head<2>().norm() / feed);
  }
  std::printf(
      "cam-contour.ngc: %.3f s at its feed, %.3f s time-optimal (%zu segments), "
      "fastest at %.4f of its F\n",
      programmed->duration(), motion_duration(motion), motion.size(), worst);
  EXPECT_LE(worst, 1.0 + 1e-3);
  EXPECT_GE(worst, 0.99);
  EXPECT_LE(motion_duration(motion), programmed->duration());
  EXPECT_LT((motion.back().end - programmed->segments.back().end).norm(), 1e-9);
}

// A sharp corner blended within 0.02 mm at 30 m/min: the blend's arc (about 0.05 mm of radius)
// is run in well under the 20 ms the motion is smoothed over, so a plan that slows for it only
// there arrives much faster than planned (the plan check found 12 kN for 750 N drives). The
// planner caps the τ around such a dip at its speed: the check passes, line into line and line
// into arc, and the motion is still faster than at the programmed feed.
TEST(FastestProgram, ASmallBlendAtAHighFeedPassesTheCheck) {
  const MachineConfig config;
  for (const char* text : {"G21 G90 G64 P0.02\nG1 X1050 Y-550 C0 F30000\nG1 X1150\nG1 Y-450\nM2\n",
                           "G21 G90 G64 P0.02\nG1 X1110 Y-550 C0 F30000\nG1 X1190\n"
                           "G3 X1190 Y-550 I-40 J0\nM2\n"}) {
    SCOPED_TRACE(text);
    const ParsedProgram parsed = parse_program(text);
    ASSERT_TRUE(parsed.ok()) << to_string(parsed.error());
    ProgramPlanning planning;
    planning.path = config.path;
    const FastestProgram fastest =
        fastest_program(*parsed, kHome, planning, config.machine, config.control);
    ASSERT_TRUE(fastest.planned.ok()) << to_string(fastest.planned.error());
    EXPECT_TRUE(fastest.verdict.ok) << fastest.verdict.reason;
    EXPECT_LE(fastest.verdict.peak_drive_force, config.machine.limits.drive_force);
    const PlannedProgram programmed = plan_program(*parsed, kHome, planning);
    ASSERT_TRUE(programmed.ok());
    std::printf("blended corner at F30000: %.3f s time-optimal, %.3f s at its feed, peak %.0f N\n",
                fastest.planned->duration(), programmed->duration(),
                fastest.verdict.peak_drive_force);
    EXPECT_LT(fastest.planned->duration(), programmed->duration());
  }
}

// A line out of reach: the plan check refuses where the path leaves the workspace, with its
// reason and the segment (of that line) it refused.
TEST(FastestProgram, ALineOutOfReachIsRefusedWithTheReason) {
  const MachineConfig config;
  const ParsedProgram parsed =
      parse_program("G21 G90 G64\nG1 X1150 Y-550 C0 F6000\nG1 X4000 F6000\nM2\n");
  ASSERT_TRUE(parsed.ok()) << to_string(parsed.error());
  ProgramPlanning planning;
  planning.path = config.path;
  const FastestProgram fastest =
      fastest_program(*parsed, kHome, planning, config.machine, config.control);
  ASSERT_TRUE(fastest.planned.ok()) << to_string(fastest.planned.error());
  EXPECT_FALSE(fastest.verdict.ok);
  EXPECT_EQ(fastest.verdict.code, PlanRefusal::workspace) << fastest.verdict.reason;
  // The segment refused is one of line 3's.
  ASSERT_GE(fastest.verdict.segment, 0);
  ASSERT_LT(static_cast<std::size_t>(fastest.verdict.segment), fastest.planned->segments.size());
  EXPECT_EQ(
      fastest.planned->segments[static_cast<std::size_t>(fastest.verdict.segment)].source_line, 3);
}

}  // namespace
}  // namespace archi
