// Generated grids with start/goal queries for testing a clearance-keeping planner, after
// BotLab's astar_test (seed report III-C, Tables VIII-IX: empty, filled, narrow and wide
// constriction, convex, maze; some queries must fail).
//
// Every grid is 200 x 200 cells at 0.05 m (10 m x 10 m: the size of BotLab's
// data/astar/maze.map; the report gives no sizes, BotLab's narrow and wide maps are 15 m),
// origin (-5 m, -5 m) so (0, 0) is the centre, built in code without data files and without a
// clock or a shared random generator (the maze uses its own fixed-seed std::mt19937 and no
// distribution classes, so it is the same with every standard library):
//   empty   all free, no walls (off-map queries fail)
//   filled  all occupied (every query fails)
//   narrow  a 0.2 m wall across the arena with a 0.3 m gap (4 passable cells for a 0.1 m
//           clearance), and a room behind a 0.1 m slit the robot cannot pass
//   wide    the same wall with a 1 m gap, and a box with no opening
//   convex  a disc, a triangle and a rectangle in an arena
//   maze    a 20 x 20 perfect maze of 0.5 m cells (0.05 m walls, recursive backtracker), one
//           corner cell left out (sealed)
// "Arena" grids have a one-cell wall along the map edge. The queries assume the default
// AStarOptions (min_clearance_m 0.1) and ObstacleDistanceOptions; starts and goals are cell
// centres.
#pragma once

#include <string>
#include <vector>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/obstacle_distance_grid.h"

namespace mbot::planning {

struct TestGridQuery {
  WorldPoint start;  // map frame, m
  WorldPoint goal;
  PlanStatus expected = PlanStatus::kOk;  // kOk: a path must be found
  std::string what;                       // one-line description, e.g. "through the gap"
};

struct TestGrid {
  std::string name;
  common::OccupancyMap map;
  std::vector<TestGridQuery> queries;
};

// The six grids in the order of the header comment.
std::vector<TestGrid> makeTestGrids();

// Checks a planned path against the occupancy map itself, independently of the distance grid
// and line-of-sight code the planner and simplifier use. A cell is an obstacle by
// `obstacle_options`' rules (occupied_threshold, unknown_is_obstacle; off the map is not an
// obstacle) and is "safe" when it is on the map, not an obstacle, and no obstacle cell centre
// is closer than min_clearance_m to its centre (1e-6 m tolerance, as isPassable()). Checks:
//   - `cells` is non-empty, starts at `start`, ends at `goal`, every step is one 8-connected
//     move, and both cells beside a diagonal move are safe (no corner cutting);
//   - every cell of `cells` is safe;
//   - `waypoints` is non-empty, its first and last points lie in `start` and `goal`, and every
//     cell whose closed square the segment between consecutive waypoints touches is safe.
// Empty when all hold, else a message naming the first violation (cell, segment index).
std::string checkPlannedPath(const common::OccupancyMap& map,
                             const ObstacleDistanceOptions& obstacle_options,
                             double min_clearance_m, const Cell& start, const Cell& goal,
                             const std::vector<Cell>& cells,
                             const std::vector<WorldPoint>& waypoints);

}  // namespace mbot::planning
