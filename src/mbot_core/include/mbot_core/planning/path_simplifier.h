// From an A* cell path to waypoints a motion controller can follow.
#pragma once

#include <string>
#include <vector>

#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/obstacle_distance_grid.h"

namespace mbot::planning {

struct PathSimplifierOptions {
  // A shortcut between two waypoints is taken only if every cell the straight segment between
  // their centres touches is passable with this clearance (isPassable()). Use the planner's
  // min_clearance_m (>= 0).
  double min_clearance_m = 0.1;
  // Segments longer than this are split into equal parts (0 = no limit; else > 0).
  double max_segment_length_m = 0.0;

  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

// Every cell the segment between the centres of a and b touches (a "supercover" line; where
// the segment passes exactly through a cell corner both cells beside the corner count, the
// same rule as A*'s no corner cutting) is passable with min_clearance_m. Off-map cells fail.
bool hasLineOfSight(const ObstacleDistanceGrid& grid, const Cell& a, const Cell& b,
                    double min_clearance_m);

// Drops the interior cells where the path goes straight on, then shortcuts greedily: from each
// kept cell, the next kept one is the farthest later cell reached through consecutive line-of-
// sight checks (the scan stops at the first blocked one). The first and last cells are always
// kept; a turning point is dropped only when the shortcut over it keeps the clearance. Empty
// in, empty out; one cell, one out.
std::vector<Cell> simplifyCells(const std::vector<Cell>& path, const ObstacleDistanceGrid& grid,
                                double min_clearance_m);

// simplifyCells() with the options' clearance, as cell centres in the map frame (m), then
// segments longer than max_segment_length_m split evenly (the added points lie on the
// segment). `options` must be valid; throws std::invalid_argument otherwise.
std::vector<WorldPoint> simplifyPath(const std::vector<Cell>& path,
                                     const ObstacleDistanceGrid& grid,
                                     const PathSimplifierOptions& options);

}  // namespace mbot::planning
