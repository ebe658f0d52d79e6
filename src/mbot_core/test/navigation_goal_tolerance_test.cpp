#include <gtest/gtest.h>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/planning/goal_tolerance.h"

namespace mbot::navigation {
namespace {

// 20 x 10 free map at 0.1 m (origin 0, 0) with a wall along column 5 (x in [0.5, 0.6)).
planning::ObstacleDistanceGrid wallGrid() {
  common::OccupancyMap map;
  map.width = 20;
  map.height = 10;
  map.resolution_m = 0.1;
  map.cells.assign(200, common::kFreeCell);
  for (int row = 0; row < 10; ++row) map.cells[row * 20 + 5] = common::kOccupiedCell;
  planning::ObstacleDistanceOptions o;
  o.unknown_is_obstacle = true;
  return planning::ObstacleDistanceGrid(map, o);
}

TEST(GoalCandidates, NearestPassableCentreFirst) {
  const auto g = wallGrid();
  // Goal in the wall cell (5, 4); clearance 0.2 m: columns 3 and 7 (0.2 m from the wall's
  // centre) are the nearest passable ones, 0.2 m away each; row 4 first, then 3 and 5.
  const auto c = goalCandidates(g, {0.55, 0.45}, 0.25, 0.2, 100);
  ASSERT_GE(c.size(), 2u);
  EXPECT_NEAR(c[0].x_m, 0.35, 1e-9);  // column 3 before column 7 (lower column on a tie)
  EXPECT_NEAR(c[0].y_m, 0.45, 1e-9);
  EXPECT_NEAR(c[1].x_m, 0.75, 1e-9);
  EXPECT_NEAR(c[1].y_m, 0.45, 1e-9);
  for (const auto& p : c) {
    EXPECT_LE(std::abs(p.x_m - 0.55), 0.25 + 1e-9);
    EXPECT_LE(std::abs(p.y_m - 0.45), 0.25 + 1e-9);
  }
}

TEST(GoalCandidates, ASquareNotADisc) {
  const auto g = wallGrid();
  // From (1.25, 0.45) with tolerance 0.1: the 3 x 3 block of centres; corners are 0.141 away.
  const auto c = goalCandidates(g, {1.25, 0.45}, 0.1, 0.0, 100);
  EXPECT_EQ(c.size(), 9u);
  EXPECT_NEAR(c[0].x_m, 1.25, 1e-9);
  EXPECT_NEAR(c[0].y_m, 0.45, 1e-9);
}

TEST(GoalCandidates, LimitedAndEmptyCases) {
  const auto g = wallGrid();
  EXPECT_EQ(goalCandidates(g, {1.25, 0.45}, 0.3, 0.0, 4).size(), 4u);
  EXPECT_TRUE(goalCandidates(g, {1.25, 0.45}, 0.0, 0.0, 4).empty());
  EXPECT_TRUE(goalCandidates(g, {1.25, 0.45}, -1.0, 0.0, 4).empty());
  EXPECT_TRUE(goalCandidates(g, {0.55, 0.45}, 0.05, 0.2, 100).empty());  // only the wall
  EXPECT_TRUE(goalCandidates(g, {50.0, 50.0}, 0.5, 0.0, 100).empty());   // far off the map
  EXPECT_TRUE(goalCandidates(planning::ObstacleDistanceGrid(), {0.0, 0.0}, 0.5, 0.0, 9).empty());
}

TEST(GoalCandidates, GoalJustOffTheMapFindsTheEdge) {
  const auto g = wallGrid();
  const auto c = goalCandidates(g, {-0.05, 0.45}, 0.1, 0.0, 100);
  ASSERT_FALSE(c.empty());
  EXPECT_NEAR(c[0].x_m, 0.05, 1e-9);
  EXPECT_NEAR(c[0].y_m, 0.45, 1e-9);
}

}  // namespace
}  // namespace mbot::navigation
