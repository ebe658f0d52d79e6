#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "mbot_core/navigation/frontiers.h"

namespace mbot::navigation {
namespace {

using common::OccupancyMap;

// Rows written top (highest row) first, as the map would be drawn: '.' free, '#' occupied,
// '?' unknown.
OccupancyMap makeMap(const std::vector<std::string>& rows, double res = 0.1) {
  OccupancyMap m;
  m.height = static_cast<int>(rows.size());
  m.width = static_cast<int>(rows[0].size());
  m.resolution_m = res;
  m.cells.assign(static_cast<size_t>(m.width) * m.height, common::kUnknownCell);
  for (int i = 0; i < m.height; ++i) {
    const int row = m.height - 1 - i;
    for (int col = 0; col < m.width; ++col) {
      const char ch = rows[i][col];
      m.cells[static_cast<size_t>(row) * m.width + col] =
          ch == '.' ? common::kFreeCell
                    : (ch == '#' ? common::kOccupiedCell : common::kUnknownCell);
    }
  }
  return m;
}

// World centre of a cell, for the robot position.
double c(int i, double res = 0.1) { return (i + 0.5) * res; }

std::vector<std::pair<int, int>> sortedCells(const Frontier& f) {
  std::vector<std::pair<int, int>> out;
  for (const GridCell& g : f.cells) out.emplace_back(g.col, g.row);
  std::sort(out.begin(), out.end());
  return out;
}

// Every frontier cell of a result, sorted.
std::vector<std::pair<int, int>> allCells(const FrontierResult& r) {
  std::vector<std::pair<int, int>> out;
  for (const Frontier& f : r.frontiers)
    for (const GridCell& g : f.cells) out.emplace_back(g.col, g.row);
  std::sort(out.begin(), out.end());
  return out;
}

FrontierOptions noMinimum() {
  FrontierOptions o;
  o.min_frontier_length_m = 0.0;
  return o;
}

TEST(NavigationFrontiers, HalfKnownGrid) {
  const OccupancyMap m = makeMap({
      "...???",
      "...???",
      "...???",
      "...???",
  });
  const FrontierDetector d(FrontierOptions{});
  const FrontierResult r = d.find(m, c(0), c(0));
  ASSERT_EQ(r.status, FrontierStatus::kOk) << r.message;
  EXPECT_FALSE(r.start_moved);
  EXPECT_EQ(r.reachable_cells, 12);
  ASSERT_EQ(r.frontiers.size(), 1u);
  const Frontier& f = r.frontiers[0];
  EXPECT_EQ(sortedCells(f), (std::vector<std::pair<int, int>>{{2, 0}, {2, 1}, {2, 2}, {2, 3}}));
  EXPECT_NEAR(f.centroid.x, 0.25, 1e-12);
  EXPECT_NEAR(f.centroid.y, 0.20, 1e-12);
  EXPECT_NEAR(f.length_m, 0.4, 1e-12);
  EXPECT_NEAR(f.centroid_distance_m, std::hypot(0.25 - 0.05, 0.20 - 0.05), 1e-12);
  // Default navigability: clearance 0.1 m = every 4-neighbour known free, so only (1, 1) and
  // (1, 2) qualify; (1, 1) is nearer the robot (2 BFS steps).
  ASSERT_TRUE(f.has_target);
  EXPECT_EQ(f.target_cell, (GridCell{1, 1}));
  EXPECT_NEAR(f.target.x, 0.15, 1e-12);
  EXPECT_NEAR(f.target.y, 0.15, 1e-12);
  EXPECT_NEAR(f.target_path_distance_m, 0.2, 1e-12);
}

// A wall seen at a glancing angle: hits every few cells, unknown cells between them. With
// wall_gap_cells the short runs hide nothing; a longer run, and a run that ends in free space (an
// opening) or in unknown, still do.
TEST(NavigationFrontiers, WallGapCellsIgnoreShortUnknownRunsInAWall) {
  const OccupancyMap m = makeMap({
      "??????????????",
      "#??#???#????.?",
      "..............",
      "..............",
  });
  FrontierOptions o = noMinimum();
  const FrontierResult off = FrontierDetector(o).find(m, c(0), c(0));
  ASSERT_EQ(off.status, FrontierStatus::kOk) << off.message;
  // Row 1 (the free row under the wall): every cell under an unknown one, i.e. all but the four
  // under a hit ('#' at 0, 3, 7) or under the free cell (12); and that free cell (12, 2) itself.
  EXPECT_EQ(allCells(off).size(), 11u);

  o.wall_gap_cells = 3;
  const FrontierResult on = FrontierDetector(o).find(m, c(0), c(0));
  ASSERT_EQ(on.status, FrontierStatus::kOk) << on.message;
  // The runs of 2 (cols 1-2) and 3 (4-6) are closed; the run of 4 (8-11) ends in the free
  // cell 12 and stays, as does 13 (it ends off the map), and (12, 2) under the unknown top row.
  EXPECT_EQ(allCells(on),
            (std::vector<std::pair<int, int>>{{8, 1}, {9, 1}, {10, 1}, {11, 1}, {12, 2}, {13, 1}}));

  o.wall_gap_cells = 2;
  // The run of 3 is too long now: 4, 5, 6 are frontier cells again.
  EXPECT_EQ(allCells(FrontierDetector(o).find(m, c(0), c(0))).size(), 9u);
  o.wall_gap_cells = -1;
  EXPECT_NE(o.validate("").find("wall_gap_cells"), std::string::npos);
}

// The line is the one across the step: a vertical wall with gaps, the free side to its left.
TEST(NavigationFrontiers, WallGapCellsAlongAColumn) {
  const OccupancyMap m = makeMap({
      "..#?",
      "..??",
      "..??",
      "..#?",
  });
  FrontierOptions o = noMinimum();
  o.wall_gap_cells = 2;
  const FrontierResult r = FrontierDetector(o).find(m, c(0), c(0));
  ASSERT_EQ(r.status, FrontierStatus::kOk) << r.message;
  EXPECT_TRUE(r.frontiers.empty());
  o.wall_gap_cells = 1;
  const FrontierResult r1 = FrontierDetector(o).find(m, c(0), c(0));
  ASSERT_EQ(r1.frontiers.size(), 1u);
  EXPECT_EQ(sortedCells(r1.frontiers[0]), (std::vector<std::pair<int, int>>{{1, 1}, {1, 2}}));
}

TEST(NavigationFrontiers, NavigablePredicateChoosesTarget) {
  const OccupancyMap m = makeMap({
      "...???",
      "...???",
      "...???",
      "...???",
  });
  const FrontierDetector d(FrontierOptions{});
  int calls = 0;
  const FrontierResult r = d.find(m, c(0), c(0), [&](int col, int row) {
    ++calls;
    return col >= 1 && row >= 2;
  });
  ASSERT_EQ(r.frontiers.size(), 1u);
  ASSERT_TRUE(r.frontiers[0].has_target);
  EXPECT_EQ(r.frontiers[0].target_cell, (GridCell{1, 2}));
  EXPECT_NEAR(r.frontiers[0].target_path_distance_m, 0.3, 1e-12);
  EXPECT_GT(calls, 0);
  EXPECT_LE(calls, 12);  // each reachable cell asked at most once

  // Nothing navigable near the frontier: reported without a target.
  const FrontierResult none = d.find(m, c(0), c(0), [](int, int) { return false; });
  ASSERT_EQ(none.frontiers.size(), 1u);
  EXPECT_FALSE(none.frontiers[0].has_target);

  // The target must lie within target_radius_m of a frontier cell.
  FrontierOptions tight;
  tight.target_radius_m = 0.1;  // one cell
  const FrontierResult near =
      FrontierDetector(tight).find(m, c(0), c(0), [](int col, int) { return col == 0; });
  ASSERT_EQ(near.frontiers.size(), 1u);
  EXPECT_FALSE(near.frontiers[0].has_target);  // column 0 is 2 cells from the frontier
}

TEST(NavigationFrontiers, WallHidesUnreachableFrontierAndDiagonalCellsGroup) {
  const OccupancyMap m = makeMap({
      "?...#.?",
      "....#.?",
      "....#.?",
      "....#.?",
      "....#.?",
  });
  const FrontierDetector d(noMinimum());
  const FrontierResult r = d.find(m, c(0), c(0));
  ASSERT_EQ(r.status, FrontierStatus::kOk);
  EXPECT_EQ(r.reachable_cells, 19);
  // Only the cells next to the unknown top-left corner; the free column behind the wall,
  // though next to unknown space, is not reachable.
  ASSERT_EQ(r.frontiers.size(), 1u);
  EXPECT_EQ(sortedCells(r.frontiers[0]), (std::vector<std::pair<int, int>>{{0, 3}, {1, 4}}));
  EXPECT_NEAR(r.frontiers[0].centroid.x, 0.10, 1e-12);
  EXPECT_NEAR(r.frontiers[0].centroid.y, 0.40, 1e-12);
  EXPECT_NEAR(r.frontiers[0].length_m, 0.2, 1e-12);

  // From behind the wall it is the other way round.
  const FrontierResult behind = d.find(m, c(5), c(2));
  ASSERT_EQ(behind.frontiers.size(), 1u);
  EXPECT_EQ(behind.frontiers[0].cells.size(), 5u);
  EXPECT_NEAR(behind.frontiers[0].centroid.x, 0.55, 1e-12);

  // The minimum length filter drops the 0.2 m frontier and counts it.
  FrontierOptions o;
  o.min_frontier_length_m = 0.25;
  const FrontierResult filtered = FrontierDetector(o).find(m, c(0), c(0));
  EXPECT_TRUE(filtered.frontiers.empty());
  EXPECT_EQ(filtered.dropped_short, 1);
  o.min_frontier_length_m = 0.2;  // exactly the length: kept
  EXPECT_EQ(FrontierDetector(o).find(m, c(0), c(0)).frontiers.size(), 1u);
}

TEST(NavigationFrontiers, TwoFrontiersSortedByCentroidDistance) {
  const OccupancyMap m = makeMap({
      "#########",
      "?.......?",
      "?.......?",
      "?.......?",
      "#########",
  });
  // With the default 0.5 m radius the robot's own cell would be the target of both.
  FrontierOptions o = noMinimum();
  o.target_radius_m = 0.1;
  const FrontierResult r = FrontierDetector(o).find(m, c(3), c(2));
  ASSERT_EQ(r.frontiers.size(), 2u);
  const Frontier& left = r.frontiers[0];
  const Frontier& right = r.frontiers[1];
  EXPECT_EQ(sortedCells(left), (std::vector<std::pair<int, int>>{{1, 1}, {1, 2}, {1, 3}}));
  EXPECT_EQ(sortedCells(right), (std::vector<std::pair<int, int>>{{7, 1}, {7, 2}, {7, 3}}));
  EXPECT_NEAR(left.centroid.x, 0.15, 1e-12);
  EXPECT_NEAR(left.centroid.y, 0.25, 1e-12);
  EXPECT_NEAR(right.centroid.x, 0.75, 1e-12);
  EXPECT_NEAR(left.length_m, 0.3, 1e-12);
  EXPECT_LT(left.centroid_distance_m, right.centroid_distance_m);
  ASSERT_TRUE(left.has_target);
  ASSERT_TRUE(right.has_target);
  EXPECT_EQ(left.target_cell, (GridCell{2, 2}));
  EXPECT_EQ(right.target_cell, (GridCell{6, 2}));
  EXPECT_NEAR(left.target_path_distance_m, 0.1, 1e-12);
  EXPECT_NEAR(right.target_path_distance_m, 0.3, 1e-12);
  const FrontierResult wide = FrontierDetector(noMinimum()).find(m, c(3), c(2));
  ASSERT_EQ(wide.frontiers.size(), 2u);
  EXPECT_EQ(wide.frontiers[0].target_cell, (GridCell{3, 2}));
  EXPECT_EQ(wide.frontiers[0].target_path_distance_m, 0.0);
}

TEST(NavigationFrontiers, ClosedRoomHasNoFrontiers) {
  const OccupancyMap m = makeMap({
      "???????",
      "?#####?",
      "?#...#?",
      "?#...#?",
      "?#####?",
      "???????",
  });
  const FrontierResult r = FrontierDetector(noMinimum()).find(m, c(3), c(3));
  ASSERT_EQ(r.status, FrontierStatus::kOk);
  EXPECT_EQ(r.reachable_cells, 6);
  EXPECT_TRUE(r.frontiers.empty());
  EXPECT_EQ(r.dropped_short, 0);
}

TEST(NavigationFrontiers, StartOutsideFreeSpace) {
  const OccupancyMap m = makeMap({
      "#####",
      "#...?",
      "#...?",
      "#####",
  });
  const FrontierDetector d(noMinimum());
  // On a wall cell next to free space: start from the nearest free cell.
  FrontierResult r = d.find(m, c(0), c(1));
  ASSERT_EQ(r.status, FrontierStatus::kOk) << r.message;
  EXPECT_TRUE(r.start_moved);
  EXPECT_EQ(r.start_cell, (GridCell{1, 1}));
  EXPECT_EQ(r.frontiers.size(), 1u);
  // Just off the map edge: also recovered.
  r = d.find(m, -0.05, c(2));
  ASSERT_EQ(r.status, FrontierStatus::kOk) << r.message;
  EXPECT_EQ(r.start_cell, (GridCell{1, 2}));
  // Far off the map.
  r = d.find(m, 10.0, 10.0);
  EXPECT_EQ(r.status, FrontierStatus::kRobotOffMap);
  EXPECT_NE(r.message.find("off the map"), std::string::npos) << r.message;
  EXPECT_TRUE(r.frontiers.empty());
  // In unknown space with no free cell close by.
  const OccupancyMap unknown = makeMap({"??????????", "??????????", ".?????????"});
  r = d.find(unknown, c(9), c(2));
  EXPECT_EQ(r.status, FrontierStatus::kNoFreeStartCell);
  EXPECT_NE(r.message.find("not free"), std::string::npos) << r.message;
}

TEST(NavigationFrontiers, RotatedOffsetMapAndBadInput) {
  OccupancyMap m = makeMap({"..?", "..?"});
  m.origin_x_m = 1.0;
  m.origin_y_m = 2.0;
  m.origin_yaw_rad = M_PI / 2;  // map x axis along world +y
  const WorldPoint p = cellCenter(m, GridCell{1, 0});
  EXPECT_NEAR(p.x, 1.0 - 0.05, 1e-12);
  EXPECT_NEAR(p.y, 2.0 + 0.15, 1e-12);
  EXPECT_EQ(worldToCell(m, p.x, p.y), (GridCell{1, 0}));
  const FrontierResult r = FrontierDetector(noMinimum()).find(m, p.x, p.y);
  ASSERT_EQ(r.status, FrontierStatus::kOk);
  EXPECT_EQ(r.start_cell, (GridCell{1, 0}));
  ASSERT_EQ(r.frontiers.size(), 1u);
  EXPECT_NEAR(r.frontiers[0].centroid.x, 1.0 - 0.10, 1e-12);
  EXPECT_NEAR(r.frontiers[0].centroid.y, 2.0 + 0.15, 1e-12);

  m.cells.pop_back();
  EXPECT_EQ(FrontierDetector(noMinimum()).find(m, p.x, p.y).status, FrontierStatus::kInvalidMap);

  FrontierOptions bad;
  bad.target_radius_m = 0.0;
  bad.min_frontier_length_m = -1.0;
  const std::string e = bad.validate("explorer.");
  EXPECT_NE(e.find("explorer.target_radius_m"), std::string::npos) << e;
  EXPECT_NE(e.find("explorer.min_frontier_length_m"), std::string::npos) << e;
  EXPECT_THROW(FrontierDetector{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace mbot::navigation
