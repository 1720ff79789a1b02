// The degraded stop's look ahead (rtcore/core/degraded_stop.hpp): a stop that starts where the
// three drives are conditioned but runs into their singularity is refused; a gentler ramp lowers
// the forces the three drives need.
#include <gtest/gtest.h>

#include "archi/model/jacobian.hpp"
#include "archi/model/three_drive_statics.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"
#include "degraded_stop.hpp"

namespace archi {
namespace {

constexpr double kRate = 10.0;   ///< 1/s: the default feed ramp (0.1 s)
constexpr double kLeast = 0.25;  ///< the default least conditioning

/// |k_f| at trajectory time t of `segment`.
double conditioning_at(const Machine& m, const Segment& segment, double t, int failed) {
  return three_drive_conditioning(*jacobian(m.geometry, sample(segment, t).pose), failed);
}

// The paper's move without drive 1: |k1| falls from 0.41 to 0 near θ = 45°.
TEST(DegradedStopCheck, RefusesAStopThatRunsIntoTheThreeDrivesSingularity) {
  const Machine m;
  const Segment paper = paper_move_segment();
  // The first time at which the three drives are just conditioned enough.
  double t = 0.0;
  while (conditioning_at(m, paper, t, 0) > 0.28) t += 0.0005;
  ASSERT_GT(conditioning_at(m, paper, t, 0), kLeast);
  const ThreeDriveStop stop =
      check_trajectory_stop(m, 0, kLeast, SegmentWindow{&paper, 1}, 1, 0, t, 1.0, kRate);
  EXPECT_FALSE(stop.feasible) << "the stop goes on toward k1 = 0";
  EXPECT_LT(stop.min_conditioning, kLeast);
  EXPECT_NEAR(stop.duration, 0.1, 1e-12);
  // At a tenth of the feed the stop is short enough to stay where they are conditioned.
  const ThreeDriveStop slow =
      check_trajectory_stop(m, 0, kLeast, SegmentWindow{&paper, 1}, 1, 0, t, 0.1, kRate);
  EXPECT_TRUE(slow.feasible) << slow.min_conditioning;
  // Without drive 2 the same stop is well conditioned all the way.
  const ThreeDriveStop drive2 =
      check_trajectory_stop(m, 1, kLeast, SegmentWindow{&paper, 1}, 1, 0, t, 1.0, kRate);
  EXPECT_TRUE(drive2.feasible);
  EXPECT_GT(drive2.min_conditioning, 0.4);
}

TEST(DegradedStopCheck, AGentlerRampNeedsLessForceAndEndsAtTheMotionsEndIfThatComesFirst) {
  Machine m;
  const Segment paper = paper_move_segment();
  const double t = 0.5 * paper.duration;  // full speed, the middle of the move
  const ThreeDriveStop normal =
      check_trajectory_stop(m, 1, kLeast, SegmentWindow{&paper, 1}, 1, 0, t, 1.0, kRate);
  const ThreeDriveStop gentle =
      check_trajectory_stop(m, 1, kLeast, SegmentWindow{&paper, 1}, 1, 0, t, 1.0, kRate / 4.0);
  ASSERT_TRUE(normal.feasible && gentle.feasible);
  EXPECT_LT(gentle.peak_force, normal.peak_force);
  // Drives just too weak for the normal ramp hold the gentle one.
  m.limits.drive_force = 0.5 * (normal.peak_force + gentle.peak_force);
  EXPECT_FALSE(
      check_trajectory_stop(m, 1, kLeast, SegmentWindow{&paper, 1}, 1, 0, t, 1.0, kRate).feasible);
  EXPECT_TRUE(
      check_trajectory_stop(m, 1, kLeast, SegmentWindow{&paper, 1}, 1, 0, t, 1.0, kRate / 4.0)
          .feasible);
  // Near its end the move ends at rest before the ramp would: checked up to there.
  const ThreeDriveStop late = check_trajectory_stop(Machine{}, 1, kLeast, SegmentWindow{&paper, 1},
                                                    1, 0, paper.duration - 0.001, 1.0, kRate / 4.0);
  EXPECT_TRUE(late.feasible);
}

TEST(DegradedStopCheck, AJogStopIsCheckedToRest) {
  const Machine m;
  Jog jog;
  jog.reset(Pose(1.15, -0.575, radians(45.0)));  // |k1| ≈ 0.01 here
  ASSERT_TRUE(jog.command(PoseRate(0.2, 0.0, 0.0)));
  for (int i = 0; i < 400; ++i) jog.step(0.0005);
  const ThreeDriveStop without1 = check_jog_stop(m, 0, kLeast, jog, 0.0005);
  EXPECT_FALSE(without1.feasible);
  const ThreeDriveStop without2 = check_jog_stop(m, 1, kLeast, jog, 0.0005);
  EXPECT_TRUE(without2.feasible);
  EXPECT_NEAR(without2.duration, 0.2 / 2.0, 0.002) << "0.2 m/s at 2 m/s²";
}

}  // namespace
}  // namespace archi
