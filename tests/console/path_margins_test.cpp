// Where a path passes near a workspace limit, against the geometry worked out here: at θ = 0
// and y = −0.5 m drive 1 sits at q1 = x − d − √(L² − 0.5²), so a line along x towards
// smaller x nears the start of its stroke (q1 = 0) at a known x.
#include "path_margins.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "archi/trajectory/path.hpp"

namespace archi::console {
namespace {

const Machine kMachine;
const double kQ1AtZero =
    kMachine.geometry.half_width +
    std::sqrt(kMachine.geometry.arm_length[0] * kMachine.geometry.arm_length[0] -
              0.25);  // x where q1 = 0 at y = −0.5, θ = 0 (0.779 m)

TEST(PathMargins, MarksTheStretchWithinTheStrokeMarginAndNothingElse) {
  const WorkspaceMargin margin;              // 20 mm
  const double closest = kQ1AtZero + 0.011;  // 11 mm from the stroke's start
  const std::vector<Segment> path = {
      line_segment(Pose(1.1, -0.5, 0.0), Pose(closest, -0.5, 0.0), 1.0, Profile::path),
      line_segment(Pose(closest, -0.5, 0.0), Pose(1.1, -0.5, 0.0), 1.0, Profile::path)};
  const std::vector<NearStretch> near = near_stretches(kMachine, margin, path);
  ASSERT_EQ(near.size(), 1u) << "in and out again: one stretch";
  const NearStretch& s = near.front();
  EXPECT_EQ(s.limit, NearLimit::stroke);
  EXPECT_NEAR(s.used, 1.0 - 11.0 / 20.0, 1e-6);
  EXPECT_EQ(s.what.toStdString(), "drive 1 11.0 mm from the end of its stroke");
  double lowest = 1e9, highest = -1e9;
  for (const Pose& x : s.points) {
    lowest = std::min(lowest, x.x());
    highest = std::max(highest, x.x());
  }
  EXPECT_NEAR(lowest, closest, 1e-9);
  // Up to the margin, plus at most the 1 mm step to the point after.
  EXPECT_GT(highest, kQ1AtZero + 0.0195);
  EXPECT_LT(highest, kQ1AtZero + 0.020 + 0.0011);
  // A stroke margin of 10 mm: this path never comes that near.
  EXPECT_TRUE(
      near_stretches(kMachine, WorkspaceMargin{0.010, margin.arm_angle, margin.spacing}, path)
          .empty());
  EXPECT_EQ(nearest(near), &near.front());
  EXPECT_EQ(nearest({}), nullptr);
}

TEST(PathMargins, APreviewsPosesAreCheckedAsTheyAre) {
  std::vector<Pose> poses;  // from 1.1 m to 0.785 m in steps of 3 mm: 6 mm from the end
  for (int i = 0; i <= 105; ++i) poses.emplace_back(1.1 - 0.003 * i, -0.5, 0.0);
  const std::vector<NearStretch> near = near_stretches(kMachine, WorkspaceMargin{}, poses);
  ASSERT_EQ(near.size(), 1u);
  EXPECT_NEAR(near.front().points.back().x(), 0.785, 1e-9) << "to the path's end";
  EXPECT_NEAR(near.front().used, 1.0 - (0.785 - kQ1AtZero) / 0.020, 1e-6);
  for (const Pose& x : near.front().points) EXPECT_LT(x.x(), kQ1AtZero + 0.020);
  EXPECT_EQ(near.front().points.size(), 5u);  // 0.797, 0.794, 0.791, 0.788, 0.785
}

TEST(PathMargins, KeepsTheStretchesNearestTheirLimitInPathOrderAndCountsTheRest) {
  std::vector<NearStretch> near(10);
  for (std::size_t k = 0; k < near.size(); ++k) {
    near[k].used = (k % 2 == 0) ? 0.1 * static_cast<double>(k) : 0.01;
    near[k].line = static_cast<int>(k) + 1;
  }
  EXPECT_EQ(keep_nearest(near, 3), 7u);
  ASSERT_EQ(near.size(), 3u);
  EXPECT_EQ(near[0].line, 5) << "in path order";
  EXPECT_EQ(near[1].line, 7);
  EXPECT_EQ(near[2].line, 9);
  EXPECT_EQ(keep_nearest(near, 3), 0u) << "no more than asked: nothing dropped";
  EXPECT_EQ(near.size(), 3u);
}

TEST(PathMargins, AStretchAlongALimitHoldsABoundedNumberOfPoints) {
  // 1,000 times to and fro between 11 and 16 mm from the stroke's start, sampled every mm:
  // one stretch of 6,000 points.
  const double closest = kQ1AtZero + 0.011;
  const Pose a(closest, -0.5, 0.0), b(closest + 0.005, -0.5, 0.0);
  std::vector<Segment> path;
  for (int k = 0; k < 1000; ++k)
    path.push_back(k % 2 == 0 ? line_segment(a, b, 1.0, Profile::path)
                              : line_segment(b, a, 1.0, Profile::path));
  const std::vector<NearStretch> near = near_stretches(kMachine, WorkspaceMargin{}, path);
  ASSERT_EQ(near.size(), 1u);
  EXPECT_LE(near.front().points.size(), kMostStretchPoints);
  EXPECT_GT(near.front().points.size(), kMostStretchPoints / 2);
  EXPECT_NEAR(near.front().used, 1.0 - 11.0 / 20.0, 1e-6) << "its nearest point still found";
}

}  // namespace
}  // namespace archi::console
