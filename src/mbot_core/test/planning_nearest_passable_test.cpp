#include <gtest/gtest.h>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/planning/nearest_passable.h"

namespace mbot::planning {
namespace {

// 20 x 10 free map at 0.1 m with a wall along column 5 (rows 0..9).
ObstacleDistanceGrid wallGrid() {
  common::OccupancyMap map;
  map.width = 20;
  map.height = 10;
  map.resolution_m = 0.1;
  map.cells.assign(200, common::kFreeCell);
  for (int row = 0; row < 10; ++row) map.cells[row * 20 + 5] = common::kOccupiedCell;
  ObstacleDistanceOptions o;
  o.unknown_is_obstacle = true;
  return ObstacleDistanceGrid(map, o);
}

TEST(NearestPassable, PassableCellIsItself) {
  const ObstacleDistanceGrid g = wallGrid();
  Cell out;
  ASSERT_TRUE(nearestPassableCell(g, Cell{10, 4}, 0.3, 0.25, &out));
  EXPECT_EQ(out, (Cell{10, 4}));
}

TEST(NearestPassable, StepsOutOfTheClearanceBandAwayFromTheWall) {
  const ObstacleDistanceGrid g = wallGrid();
  // Column 6 is 0.1 m from the wall. With 0.25 m clearance the nearest passable columns are
  // 8 (0.3 m from the wall, 2 cells away) and 2 (0.3 m, 4 cells away).
  Cell out;
  ASSERT_TRUE(nearestPassableCell(g, Cell{6, 4}, 0.3, 0.25, &out));
  EXPECT_EQ(out, (Cell{8, 4}));
  EXPECT_TRUE(isPassable(g, out.col, out.row, 0.25));
}

TEST(NearestPassable, FailsWhenNothingIsWithinTheRadius) {
  const ObstacleDistanceGrid g = wallGrid();
  Cell out{-7, -7};
  EXPECT_FALSE(nearestPassableCell(g, Cell{6, 4}, 0.15, 0.25, &out));
  EXPECT_EQ(out, (Cell{-7, -7}));
  EXPECT_FALSE(nearestPassableCell(g, Cell{5, 4}, 0.0, 0.25, &out));
}

TEST(NearestPassable, OffTheMapFindsTheNearestInMapCell) {
  const ObstacleDistanceGrid g = wallGrid();
  Cell out;
  ASSERT_TRUE(nearestPassableCell(g, Cell{12, -2}, 0.25, 0.0, &out));
  EXPECT_EQ(out, (Cell{12, 0}));
  EXPECT_FALSE(nearestPassableCell(g, Cell{12, -5}, 0.25, 0.0, &out));
}

}  // namespace
}  // namespace mbot::planning
