// Distance from every cell of an occupancy map to the nearest obstacle (seed report II-C: the
// planner's clearance and obstacle cost are read from it).
#pragma once

#include <string>
#include <vector>

#include "mbot_core/common/occupancy_map.h"

namespace mbot::planning {

struct ObstacleDistanceOptions {
  // A cell whose value is >= occupied_threshold (1..100) is an obstacle; 0..threshold-1 are
  // free. 50 matches nav_msgs' "more likely occupied than not".
  int occupied_threshold = 50;
  // Unknown cells (value < 0) are obstacles when true (a robot should not plan through space
  // it has not seen), free when false.
  bool unknown_is_obstacle = true;
  // Distances are exact up to this and capped at it (also on a map with no obstacle). Keep it
  // above the planner's min_clearance_m + cost_band_m; > 0.
  double max_distance_m = 2.0;

  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

// Exact Euclidean distance (metres) between each cell's centre and the centre of the nearest
// obstacle cell (an obstacle cell has 0, its 4-neighbours one resolution, ...), capped at
// max_distance_m. Space outside the map is NOT an obstacle (the planner never leaves the map
// anyway). Same geometry as the OccupancyMap it was built from: row-major, row 0 at the origin,
// the origin is the world pose of cell (0, 0)'s outer corner, any origin yaw.
class ObstacleDistanceGrid {
 public:
  // `options` must be valid; throws std::invalid_argument with validate()'s message otherwise.
  explicit ObstacleDistanceGrid(const ObstacleDistanceOptions& options = {});
  // Builds the grid from `map` (O(cells)). Throws std::invalid_argument for a malformed map
  // (negative size, cells.size() != width * height, non-finite or non-positive resolution,
  // non-finite origin); the grid is left unchanged then.
  ObstacleDistanceGrid(const common::OccupancyMap& map, const ObstacleDistanceOptions& options);

  // Rebuilds from `map` (same contract as the constructor). Reuses the buffers.
  void setMap(const common::OccupancyMap& map);

  const ObstacleDistanceOptions& options() const { return options_; }
  int width() const { return width_; }
  int height() const { return height_; }
  double resolutionM() const { return resolution_m_; }
  double originXM() const { return origin_x_m_; }
  double originYM() const { return origin_y_m_; }
  double originYawRad() const { return origin_yaw_rad_; }
  bool inBounds(int col, int row) const {
    return col >= 0 && row >= 0 && col < width_ && row < height_;
  }

  // Distance (m) of cell (col, row); 0 off the map (outside counts as "no clearance").
  float distanceM(int col, int row) const {
    return inBounds(col, row) ? distance_m_[static_cast<size_t>(row) * width_ + col] : 0.0f;
  }
  // Whether the cell itself is an obstacle by the options' rules; true off the map.
  bool isObstacle(int col, int row) const {
    return !inBounds(col, row) || obstacle_[static_cast<size_t>(row) * width_ + col] != 0;
  }
  // Row-major distances (m), width * height.
  const std::vector<float>& distancesM() const { return distance_m_; }

  // World point (map frame, m) -> the cell containing it, false when it is off the grid (the
  // cell indices are still written: floor of the grid coordinates).
  bool worldToCell(double x_m, double y_m, int* col, int* row) const;
  // Centre of cell (col, row) in the map frame (m); any indices, no bounds check.
  void cellToWorld(int col, int row, double* x_m, double* y_m) const;

 private:
  const ObstacleDistanceOptions options_;
  int width_ = 0;
  int height_ = 0;
  double resolution_m_ = 0.05;
  double origin_x_m_ = 0.0;
  double origin_y_m_ = 0.0;
  double origin_yaw_rad_ = 0.0;
  double cos_yaw_ = 1.0;
  double sin_yaw_ = 0.0;
  std::vector<unsigned char> obstacle_;
  std::vector<float> distance_m_;
};

}  // namespace mbot::planning
