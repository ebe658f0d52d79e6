// Where to plan to when the exact goal cannot be reached: nav_msgs/GetPlan's `tolerance` ("if
// the goal is obstructed, how many metres the planner can relax the constraint in x and y").
#pragma once

#include <cstddef>
#include <vector>

#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/obstacle_distance_grid.h"

namespace mbot::planning {

// The passable cells (planning::isPassable with min_clearance_m) whose centres lie within
// tolerance_m of `goal` in x and in y (a square, as move_base searches), nearest centre first
// (ties: lower row, then lower column), at most max_cells of them. Empty when tolerance_m is
// not > 0 or not finite, the grid is empty, or none is passable.
std::vector<planning::WorldPoint> goalCandidates(const planning::ObstacleDistanceGrid& grid,
                                                 const planning::WorldPoint& goal,
                                                 double tolerance_m, double min_clearance_m,
                                                 std::size_t max_cells);

}  // namespace mbot::planning
