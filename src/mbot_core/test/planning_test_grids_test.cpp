// The BotLab-style planner test grids (planning/test_grids.h): every query of every grid,
// planned once with the default options, gives the expected status, and every path found
// keeps the clearance (cell path and simplified segments, checked against the map itself).
// No timing here: the planner_grids tool reports times.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/obstacle_distance_grid.h"
#include "mbot_core/planning/path_simplifier.h"
#include "mbot_core/planning/test_grids.h"

namespace mbot::planning {
namespace {

using common::kFreeCell;
using common::kOccupiedCell;
using common::OccupancyMap;

TEST(PlanningTestGrids, SixDeterministicTenMetreGrids) {
  const std::vector<TestGrid> a = makeTestGrids();
  const std::vector<TestGrid> b = makeTestGrids();
  const std::vector<std::string> names = {"empty", "filled", "narrow", "wide", "convex", "maze"};
  ASSERT_EQ(a.size(), names.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, names[i]);
    EXPECT_EQ(a[i].map.width, 200);
    EXPECT_EQ(a[i].map.height, 200);
    EXPECT_DOUBLE_EQ(a[i].map.resolution_m, 0.05);
    EXPECT_DOUBLE_EQ(a[i].map.origin_x_m, -5.0);
    EXPECT_DOUBLE_EQ(a[i].map.origin_y_m, -5.0);
    EXPECT_EQ(a[i].map.cells, b[i].map.cells) << a[i].name;
    EXPECT_EQ(a[i].queries.size(), b[i].queries.size()) << a[i].name;
    // Each grid has queries that must succeed and ones that must fail (filled: only failures).
    int ok = 0;
    for (const TestGridQuery& q : a[i].queries) ok += q.expected == PlanStatus::kOk ? 1 : 0;
    EXPECT_LT(ok, static_cast<int>(a[i].queries.size())) << a[i].name;
    if (a[i].name != "filled") {
      EXPECT_GE(ok, 3) << a[i].name;
    }
  }
}

TEST(PlanningTestGrids, EveryQueryHasTheExpectedStatusAndKeepsTheClearance) {
  const AStarOptions astar;  // defaults: the robot's clearance and obstacle cost
  const ObstacleDistanceOptions dist;
  PathSimplifierOptions simplify;
  simplify.min_clearance_m = astar.min_clearance_m;
  int paths = 0;
  for (const TestGrid& g : makeTestGrids()) {
    const ObstacleDistanceGrid grid(g.map, dist);
    AStarPlanner planner(astar);
    planner.setGrid(grid);
    for (const TestGridQuery& q : g.queries) {
      SCOPED_TRACE(g.name + ": " + q.what);
      const PlanResult r = planner.plan(q.start, q.goal);
      ASSERT_EQ(toString(r.status), std::string(toString(q.expected))) << r.message;
      if (!r.ok()) {
        EXPECT_TRUE(r.cells.empty());
        EXPECT_FALSE(r.message.empty());
        continue;
      }
      Cell start;
      Cell goal;
      ASSERT_TRUE(planner.worldToCell(q.start, &start));
      ASSERT_TRUE(planner.worldToCell(q.goal, &goal));
      const std::vector<WorldPoint> waypoints = simplifyPath(r.cells, grid, simplify);
      EXPECT_EQ(
          checkPlannedPath(g.map, dist, astar.min_clearance_m, start, goal, r.cells, waypoints),
          "");
      EXPECT_LE(waypoints.size(), r.cells.size());
      ++paths;
    }
  }
  EXPECT_GE(paths, 20);
}

// The checker itself must catch bad paths: a 7 x 5 grid at 0.05 m with a wall cell at (3, 2).
class PlanningCheckPlannedPath : public ::testing::Test {
 protected:
  void SetUp() override {
    map_.width = 7;
    map_.height = 5;
    map_.resolution_m = 0.05;
    map_.cells.assign(35, kFreeCell);
    map_.cells[2 * 7 + 3] = kOccupiedCell;
  }
  WorldPoint centre(int col, int row) const { return {(col + 0.5) * 0.05, (row + 0.5) * 0.05}; }
  std::string check(double clearance, const std::vector<Cell>& cells,
                    const std::vector<WorldPoint>& waypoints) const {
    return checkPlannedPath(map_, ObstacleDistanceOptions(), clearance, cells.front(), cells.back(),
                            cells, waypoints);
  }
  OccupancyMap map_;
};

TEST_F(PlanningCheckPlannedPath, AcceptsAPathAroundTheWall) {
  // Along row 0, no clearance needed.
  const std::vector<Cell> cells = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}, {5, 0}, {6, 0}};
  EXPECT_EQ(check(0.0, cells, {centre(0, 0), centre(6, 0)}), "");
  // With 0.1 m clearance row 0 is 2 cells from the wall: still fine.
  EXPECT_EQ(check(0.1, cells, {centre(0, 0), centre(6, 0)}), "");
}

TEST_F(PlanningCheckPlannedPath, RejectsCellsSegmentsAndStepsThatBreakTheRules) {
  const std::vector<Cell> through = {{0, 2}, {1, 2}, {2, 2}, {3, 2}, {4, 2}, {5, 2}, {6, 2}};
  EXPECT_NE(check(0.0, through, {centre(0, 2), centre(6, 2)}).find("cell 3 (3, 2)"),
            std::string::npos);
  // Row 1 is 0.05 m from the wall: fine without clearance, not with 0.1 m.
  const std::vector<Cell> beside = {{0, 1}, {1, 1}, {2, 1}, {3, 1}, {4, 1}, {5, 1}, {6, 1}};
  EXPECT_EQ(check(0.0, beside, {centre(0, 1), centre(6, 1)}), "");
  EXPECT_NE(check(0.1, beside, {centre(0, 1), centre(6, 1)}).find("cell 2 (2, 1)"),
            std::string::npos);
  // A good cell path whose simplified segment crosses the wall.
  const std::vector<Cell> around = {{2, 1}, {3, 1}, {4, 1}, {4, 2}, {4, 3}};
  EXPECT_EQ(check(0.0, around, {centre(2, 1), centre(4, 1), centre(4, 3)}), "");
  EXPECT_NE(check(0.0, {{2, 1}, {4, 3}}, {}).find("not one 8-connected move"), std::string::npos);
  const std::string cut = check(0.0, around, {centre(2, 1), centre(4, 3)});
  EXPECT_NE(cut.find("segment 0"), std::string::npos) << cut;
  EXPECT_NE(cut.find("touches cell (3, 2)"), std::string::npos) << cut;
  // A diagonal step past the wall cell's corner cuts it; one past free cells does not.
  EXPECT_NE(check(0.0, {{2, 2}, {3, 1}}, {centre(2, 2), centre(3, 1)}).find("cuts an unsafe"),
            std::string::npos);
  EXPECT_EQ(check(0.0, {{4, 1}, {3, 0}}, {centre(4, 1), centre(3, 0)}), "");
  // A segment that touches the wall cell only at its corner counts (the simplifier's rule):
  // centre (2, 0) -> centre (4, 2) runs along x - y = 2 through grid point (4, 2), the
  // bottom-right corner of cell (3, 2). The cell path itself goes around.
  const std::string corner =
      check(0.0, {{2, 0}, {3, 0}, {4, 1}, {4, 2}}, {centre(2, 0), centre(4, 2)});
  EXPECT_NE(corner.find("touches cell (3, 2)"), std::string::npos) << corner;
  EXPECT_EQ(
      check(0.0, {{2, 0}, {3, 0}, {4, 1}, {4, 2}}, {centre(2, 0), centre(4, 1), centre(4, 2)}), "");
  // Waypoints that do not start or end in the path's cells.
  EXPECT_NE(check(0.0, beside, {centre(1, 1), centre(6, 1)}).find("first waypoint"),
            std::string::npos);
  EXPECT_NE(check(0.0, beside, {centre(0, 1), centre(5, 1)}).find("last waypoint"),
            std::string::npos);
  EXPECT_NE(check(0.0, beside, {}).find("no waypoints"), std::string::npos);
  // Off the map.
  EXPECT_NE(check(0.0, {{6, 4}, {7, 4}}, {centre(6, 4), centre(7, 4)}).find("cell 1 (7, 4)"),
            std::string::npos);
}

}  // namespace
}  // namespace mbot::planning
