// Where a robot that stands inside the clearance band of an obstacle (after a map update, or
// pushed there by a turn) should start planning from.
#pragma once

#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/obstacle_distance_grid.h"

namespace mbot::planning {

// The passable cell (isPassable() with min_clearance_m) whose centre is nearest to the centre
// of `cell` and at most radius_m from it; ties go to the larger obstacle distance, then to the
// lower row, then column. `cell` itself when it is passable. False when there is none (also
// when `cell` is off the map and no in-map cell is within the radius).
bool nearestPassableCell(const ObstacleDistanceGrid& grid, const Cell& cell, double radius_m,
                         double min_clearance_m, Cell* out);

}  // namespace mbot::planning
