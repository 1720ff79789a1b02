// The mechanism view's workspace map against the model's own workspace check.
#include "workspace_map.hpp"

#include <gtest/gtest.h>

#include <random>

#include "archi/model/workspace.hpp"

namespace archi::console {
namespace {

TEST(WorkspaceMap, AgreesWithTheWorkspaceCheckExceptWithinACellOfTheBoundary) {
  const Machine m;
  const double cell = 0.005;
  WorkspaceMap map(m, QRectF(QPointF(-0.1, -0.95), QPointF(2.2, 0.0)), cell);
  for (double theta_deg : {0.0, 37.0, 90.0, -135.0}) {
    const double theta = radians(theta_deg);
    ASSERT_TRUE(map.update(theta, 0.0));
    std::mt19937 rng(static_cast<unsigned>(theta_deg + 400));
    std::uniform_real_distribution<double> ux(-0.1, 2.2), uy(-0.95, 0.0);
    int inside = 0, disagreements = 0;
    for (int i = 0; i < 4000; ++i) {
      const double x = ux(rng), y = uy(rng);
      const bool truth = check_workspace(m, Pose(x, y, theta)).ok();
      inside += truth;
      if (map.allowed(x, y) == truth) continue;
      ++disagreements;
      bool near_boundary = false;  // some pose within 1.5 cells is on the other side
      for (int dx = -3; dx <= 3 && !near_boundary; ++dx)
        for (int dy = -3; dy <= 3 && !near_boundary; ++dy)
          near_boundary =
              check_workspace(m, Pose(x + dx * cell / 2, y + dy * cell / 2, theta)).ok() != truth;
      EXPECT_TRUE(near_boundary) << "(" << x << ", " << y << ") at θ " << theta_deg << "°";
    }
    EXPECT_GT(inside, 200) << "the workspace at θ " << theta_deg << "° is not empty";
    EXPECT_LT(disagreements, 80);
  }
}

TEST(WorkspaceMap, RecomputesOnlyWhenTheAngleMoved) {
  const Machine m;
  WorkspaceMap map(m, QRectF(QPointF(0.0, -0.9), QPointF(2.0, 0.0)), 0.02);
  EXPECT_TRUE(map.update(0.0, radians(0.5)));
  EXPECT_FALSE(map.update(radians(0.3), radians(0.5)));
  EXPECT_TRUE(map.update(radians(0.8), radians(0.5)));
  EXPECT_NEAR(map.theta(), radians(0.8), 1e-12);
  EXPECT_EQ(map.image().width(), 100);
  EXPECT_EQ(map.image().height(), 45);
}

// Back and forth between two angles (the paper's move followed again and again): each end
// is mapped once, and the map taken again is the one a new map of that angle makes.
TEST(WorkspaceMap, AnAngleMappedBeforeIsNotMappedAgain) {
  const Machine m;
  const QRectF region(QPointF(0.0, -0.9), QPointF(2.0, 0.0));
  WorkspaceMap map(m, region, 0.02);
  auto same_as_a_new_map = [&](double theta) {
    WorkspaceMap fresh(m, region, 0.02);
    fresh.update(theta, 0.0);
    if (map.image() != fresh.image()) return false;
    for (double x = 0.01; x < 2.0; x += 0.02)
      for (double y = -0.89; y < 0.0; y += 0.02)
        if (map.allowed(x, y) != fresh.allowed(x, y)) return false;
    return true;
  };
  ASSERT_TRUE(map.update(radians(90.0), radians(0.5)));
  ASSERT_TRUE(map.update(0.0, radians(0.5)));
  EXPECT_EQ(map.computed(), 2u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(map.update(radians(90.2), radians(0.5)));
    EXPECT_NEAR(map.theta(), radians(90.0), 1e-12);
    EXPECT_TRUE(same_as_a_new_map(radians(90.0)));
    EXPECT_TRUE(map.update(radians(-0.3), radians(0.5)));
    EXPECT_TRUE(same_as_a_new_map(0.0));
  }
  EXPECT_EQ(map.computed(), 2u);
  EXPECT_TRUE(map.update(radians(45.0), radians(0.5)));
  EXPECT_EQ(map.computed(), 3u);
  EXPECT_TRUE(same_as_a_new_map(radians(45.0)));
}

TEST(WorkspaceMap, ThePapersMoveEndsAreInsideAndFlatArmsAreNot) {
  const Machine m;
  WorkspaceMap map(m, QRectF(QPointF(-0.1, -0.95), QPointF(2.2, 0.0)), 0.005);
  map.update(radians(90.0), 0.0);
  EXPECT_TRUE(map.allowed(0.95, -0.5));
  map.update(0.0, 0.0);
  EXPECT_TRUE(map.allowed(1.35, -0.65));
  EXPECT_FALSE(map.allowed(1.15, -0.03));  // arms nearly flat
  EXPECT_FALSE(map.allowed(5.0, -0.5));    // outside the mapped region
}

}  // namespace
}  // namespace archi::console
