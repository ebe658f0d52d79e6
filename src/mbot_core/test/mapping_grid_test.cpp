#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "mbot_core/common/bresenham.h"
#include "mbot_core/common/log_odds_grid.h"

namespace mbot::common {
namespace {

using Cells = std::vector<std::pair<int, int>>;

Cells line(int x0, int y0, int x1, int y1) {
  Cells cells;
  bresenhamLine(x0, y0, x1, y1, &cells);
  return cells;
}

// Slope 2/5 (and its mirror images) never has a half-way tie, so every cell is the rounding of
// the ideal line: y = 0, 0.4, 0.8, 1.2, 1.6, 2 -> 0, 0, 1, 1, 2, 2.
TEST(Bresenham, Octant1ShallowRightUp) {
  EXPECT_EQ(line(0, 0, 5, 2), (Cells{{0, 0}, {1, 0}, {2, 1}, {3, 1}, {4, 2}, {5, 2}}));
}
TEST(Bresenham, Octant2SteepRightUp) {
  EXPECT_EQ(line(0, 0, 2, 5), (Cells{{0, 0}, {0, 1}, {1, 2}, {1, 3}, {2, 4}, {2, 5}}));
}
TEST(Bresenham, Octant3SteepLeftUp) {
  EXPECT_EQ(line(0, 0, -2, 5), (Cells{{0, 0}, {0, 1}, {-1, 2}, {-1, 3}, {-2, 4}, {-2, 5}}));
}
TEST(Bresenham, Octant4ShallowLeftUp) {
  EXPECT_EQ(line(0, 0, -5, 2), (Cells{{0, 0}, {-1, 0}, {-2, 1}, {-3, 1}, {-4, 2}, {-5, 2}}));
}
TEST(Bresenham, Octant5ShallowLeftDown) {
  EXPECT_EQ(line(0, 0, -5, -2), (Cells{{0, 0}, {-1, 0}, {-2, -1}, {-3, -1}, {-4, -2}, {-5, -2}}));
}
TEST(Bresenham, Octant6SteepLeftDown) {
  EXPECT_EQ(line(0, 0, -2, -5), (Cells{{0, 0}, {0, -1}, {-1, -2}, {-1, -3}, {-2, -4}, {-2, -5}}));
}
TEST(Bresenham, Octant7SteepRightDown) {
  EXPECT_EQ(line(0, 0, 2, -5), (Cells{{0, 0}, {0, -1}, {1, -2}, {1, -3}, {2, -4}, {2, -5}}));
}
TEST(Bresenham, Octant8ShallowRightDown) {
  EXPECT_EQ(line(0, 0, 5, -2), (Cells{{0, 0}, {1, 0}, {2, -1}, {3, -1}, {4, -2}, {5, -2}}));
}

TEST(Bresenham, OffsetStartAxesDiagonalsAndPoint) {
  EXPECT_EQ(line(3, 7, 3, 7), (Cells{{3, 7}}));
  EXPECT_EQ(line(3, 7, 6, 7), (Cells{{3, 7}, {4, 7}, {5, 7}, {6, 7}}));
  EXPECT_EQ(line(3, 7, 3, 5), (Cells{{3, 7}, {3, 6}, {3, 5}}));
  EXPECT_EQ(line(3, 7, 0, 4), (Cells{{3, 7}, {2, 6}, {1, 5}, {0, 4}}));
  EXPECT_EQ(line(-1, -1, 1, 1), (Cells{{-1, -1}, {0, 0}, {1, 1}}));
}

TEST(Bresenham, ReusesTheCallersVector) {
  Cells cells;
  bresenhamLine(0, 0, 100, 37, &cells);
  ASSERT_EQ(cells.size(), 101u);
  const auto* data = cells.data();
  const size_t capacity = cells.capacity();
  bresenhamLine(5, 5, -20, 30, &cells);  // 26 cells: fits, so no reallocation
  EXPECT_EQ(cells.size(), 26u);
  EXPECT_EQ(cells.front(), std::make_pair(5, 5));
  EXPECT_EQ(cells.back(), std::make_pair(-20, 30));
  EXPECT_EQ(cells.data(), data);
  EXPECT_EQ(cells.capacity(), capacity);
}

TEST(Bresenham, FarApartEndsDoNotOverflow) {
  Cells cells;
  bresenhamLine(1 << 30, 0, (1 << 30) - 3, 1, &cells);
  EXPECT_EQ(cells.size(), 4u);
  EXPECT_EQ(cells.back(), std::make_pair((1 << 30) - 3, 1));
}

LogOddsGridOptions smallGrid() {
  LogOddsGridOptions o;
  o.width_cells = 4;
  o.height_cells = 3;
  o.resolution_m = 0.5;
  o.origin_x_m = -1.0;
  o.origin_y_m = 2.0;
  return o;
}

TEST(LogOddsGrid, DefaultOptionsAreValidAndBadOnesNamed) {
  EXPECT_EQ(LogOddsGridOptions{}.validate(), "");
  LogOddsGridOptions o;
  o.resolution_m = 0.0;
  EXPECT_EQ(o.validate("grid."), "grid.resolution_m must be finite and > 0");
  o = LogOddsGridOptions{};
  o.width_cells = 0;
  EXPECT_NE(o.validate().find("width_cells"), std::string::npos);
  o = LogOddsGridOptions{};
  o.max_log_odds = -1.0f;
  EXPECT_NE(o.validate().find("max_log_odds"), std::string::npos);
  o = LogOddsGridOptions{};
  o.occupied_threshold = 50.0f;
  EXPECT_NE(o.validate().find("occupied_threshold"), std::string::npos);
  EXPECT_THROW(LogOddsGrid{o}, std::invalid_argument);
}

TEST(LogOddsGrid, WorldToCellAndBack) {
  const LogOddsGrid grid(smallGrid());  // x in [-1, 1), y in [2, 3.5)
  int col = 0;
  int row = 0;
  EXPECT_TRUE(grid.worldToCell(-1.0, 2.0, &col, &row));  // lower-left corner belongs to (0, 0)
  EXPECT_EQ(col, 0);
  EXPECT_EQ(row, 0);
  EXPECT_TRUE(grid.worldToCell(0.74, 3.4, &col, &row));
  EXPECT_EQ(col, 3);
  EXPECT_EQ(row, 2);
  EXPECT_FALSE(grid.worldToCell(1.0, 2.0, &col, &row));  // right edge is outside
  EXPECT_EQ(col, 4);
  EXPECT_FALSE(grid.worldToCell(-1.2, 1.9, &col, &row));  // still written, for clipping
  EXPECT_EQ(col, -1);
  EXPECT_EQ(row, -1);
  EXPECT_FALSE(grid.worldToCell(1e300, NAN, &col, &row));
  EXPECT_EQ(col, 1 << 30);
  double x = 0.0;
  double y = 0.0;
  grid.cellToWorld(3, 2, &x, &y);
  EXPECT_DOUBLE_EQ(x, 0.75);
  EXPECT_DOUBLE_EQ(y, 3.25);
  EXPECT_TRUE(grid.inBounds(3, 2));
  EXPECT_FALSE(grid.inBounds(4, 0));
  EXPECT_FALSE(grid.inBounds(0, -1));
}

TEST(LogOddsGrid, UpdateClampsAfterManyUpdates) {
  LogOddsGrid grid(smallGrid());  // default clamp [-10, 10]
  for (int i = 0; i < 100; ++i) grid.update(1, 1, 3.5f);
  EXPECT_FLOAT_EQ(grid.at(1, 1), 10.0f);
  grid.update(1, 1, -1.0f);  // leaves the clamp at once
  EXPECT_FLOAT_EQ(grid.at(1, 1), 9.0f);
  for (int i = 0; i < 100; ++i) grid.update(1, 1, -1.0f);
  EXPECT_FLOAT_EQ(grid.at(1, 1), -10.0f);
  EXPECT_FALSE(grid.update(4, 0, 1.0f));
  EXPECT_FALSE(grid.update(0, 0, NAN));
  EXPECT_FALSE(grid.observed(0, 0));
  EXPECT_FLOAT_EQ(grid.at(-1, 0), 0.0f);
}

TEST(LogOddsGrid, ToOccupancyMapSeparatesUnknownFromZero) {
  LogOddsGrid grid(smallGrid());
  grid.update(0, 0, -1.0f);  // free
  grid.update(1, 0, 3.5f);   // occupied
  grid.update(2, 0, 3.5f);   // observed, back to exactly 0: free, not unknown
  grid.update(2, 0, -3.5f);
  grid.update(3, 2, 0.5f);  // just above the threshold
  const OccupancyMap map = grid.toOccupancyMap();
  EXPECT_EQ(map.width, 4);
  EXPECT_EQ(map.height, 3);
  EXPECT_DOUBLE_EQ(map.resolution_m, 0.5);
  EXPECT_DOUBLE_EQ(map.origin_x_m, -1.0);
  EXPECT_DOUBLE_EQ(map.origin_y_m, 2.0);
  EXPECT_DOUBLE_EQ(map.origin_yaw_rad, 0.0);
  const int8_t U = kUnknownCell, F = kFreeCell, O = kOccupiedCell;
  // cells[row * width + col], row 0 (bottom) first.
  const std::vector<int8_t> expected = {F, O, F, U,  //
                                        U, U, U, U,  //
                                        U, U, U, O};
  EXPECT_EQ(map.cells, expected);
}

}  // namespace
}  // namespace mbot::common
