// Frontier detection for exploration (seed report section II-C, Algorithm 4).
//
// A breadth-first search from the robot's cell over free cells (4-connected, as Algorithm 4)
// finds the reachable frontier cells: free cells with at least one unknown 4-neighbour (cells off
// the map do not count as unknown). Frontier cells are grouped into frontiers by 8-connectivity;
// each frontier gets its cells, centroid and length, and frontiers shorter than a minimum are
// dropped. For each kept frontier a target cell is chosen: the reachable cell nearest to the
// robot (BFS distance) that is navigable and within target_radius_m of one of the frontier's cells.
//
// Only frontiers the BFS reaches are reported: a frontier behind a wall is not. Cells that are
// neither free nor unknown (occupied, or >= occupied threshold) block the search.
//
// Grid conventions: common::OccupancyMap (row-major, row 0 at the bottom, origin = world pose of
// the outer corner of cell (0, 0), origin yaw honoured). World coordinates in the map frame,
// metres.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "mbot_core/common/occupancy_map.h"

namespace mbot::navigation {

struct GridCell {
  int col = 0;
  int row = 0;
  bool operator==(const GridCell& o) const { return col == o.col && row == o.row; }
};

struct WorldPoint {
  double x = 0.0;
  double y = 0.0;
};

// World position of a cell's centre, and the cell containing a world point (may be off the map).
WorldPoint cellCenter(const common::OccupancyMap& map, GridCell cell);
GridCell worldToCell(const common::OccupancyMap& map, double x_m, double y_m);

// Whether the robot may stand on (col, row), e.g. "obstacle distance >= robot radius" from the
// planner's distance grid. Only asked for in-map cells the BFS reached (free cells).
using NavigablePredicate = std::function<bool(int col, int row)>;

struct FrontierOptions {
  // A cell is free when 0 <= value <= max_free_value (nav_msgs cells 1..99 are probabilities).
  int max_free_value = 0;
  // Frontiers with length (cells * resolution) below this are dropped. >= 0.
  double min_frontier_length_m = 0.2;
  // If the robot's cell is not free (or off the map), the search starts from the nearest free
  // cell within this radius of the robot. >= 0.
  double start_search_radius_m = 0.3;
  // A frontier's target cell lies within this distance of one of its cells. > 0.
  double target_radius_m = 0.5;
  // Default navigability when no predicate is given: no non-free cell (occupied or unknown)
  // within this radius of the cell centre (0 = every free cell is navigable). >= 0.
  double default_clearance_m = 0.1;
  // An unknown cell in a run of at most this many unknown cells along a wall's line, with an
  // occupied cell at both ends, does not make its free neighbour a frontier cell (0 = off, in
  // [0, 100]): a wall seen at a glancing angle is hit every few cells, and the cells between the
  // hits hide no space (nor could the robot pass a gap that narrow). The line is the one across
  // the step from the free cell to the unknown one (a row for a step up or down, a column for a
  // step left or right).
  int wall_gap_cells = 0;

  std::string validate(const std::string& prefix = "") const;
};

struct Frontier {
  std::vector<GridCell> cells;  // in BFS discovery order, then grown 8-connected
  WorldPoint centroid;          // mean of the cell centres (may lie in unknown space)
  double length_m = 0.0;        // cells.size() * resolution
  bool has_target = false;      // false: no navigable reachable cell within target_radius_m
  GridCell target_cell;
  WorldPoint target;                    // centre of target_cell
  double target_path_distance_m = 0.0;  // BFS (4-connected) path length robot -> target
  double centroid_distance_m = 0.0;     // straight line robot position -> centroid
};

enum class FrontierStatus {
  kOk,               // search ran (frontiers may be empty: the reachable space is closed)
  kInvalidMap,       // size/resolution/cells inconsistent
  kRobotOffMap,      // robot outside the map and no free cell within start_search_radius_m
  kNoFreeStartCell,  // robot on the map but no free cell within start_search_radius_m
};

const char* toString(FrontierStatus status);

struct FrontierResult {
  FrontierStatus status = FrontierStatus::kOk;
  std::string message;       // why, for the non-ok statuses
  GridCell start_cell;       // where the BFS started
  bool start_moved = false;  // start_cell is not the robot's own cell
  int reachable_cells = 0;   // free cells reached by the BFS
  int dropped_short = 0;     // frontiers dropped by min_frontier_length_m
  // Kept frontiers, nearest centroid first (the seed's selection order).
  std::vector<Frontier> frontiers;
};

class FrontierDetector {
 public:
  // Throws std::invalid_argument with options.validate("") when invalid.
  explicit FrontierDetector(const FrontierOptions& options);

  // `navigable` may be empty: then default_clearance_m is used.
  FrontierResult find(const common::OccupancyMap& map, double robot_x_m, double robot_y_m,
                      const NavigablePredicate& navigable = {}) const;

  const FrontierOptions& options() const { return options_; }

 private:
  const FrontierOptions options_;
};

}  // namespace mbot::navigation
