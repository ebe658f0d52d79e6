// A 2D occupancy grid in ROS nav_msgs/OccupancyGrid conventions, with no ROS in it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace mbot::common {

// Cell values, as nav_msgs/OccupancyGrid has them. Values 1..99 (from a "scale" map or a
// probabilistic mapper) are occupancy probabilities in percent.
constexpr int8_t kUnknownCell = -1;
constexpr int8_t kFreeCell = 0;
constexpr int8_t kOccupiedCell = 100;

// Row-major grid: cells[row * width + col]. Row 0 is the row at the map origin, i.e. the BOTTOM
// row of a map_server image; col grows along the map's x axis, row along its y axis. The
// origin is the world pose (metres, radians) of the outer corner of cell (0, 0).
struct OccupancyMap {
  int width = 0;
  int height = 0;
  double resolution_m = 0.05;  // edge of one square cell
  double origin_x_m = 0.0;
  double origin_y_m = 0.0;
  double origin_yaw_rad = 0.0;
  std::vector<int8_t> cells;

  bool inBounds(int col, int row) const {
    return col >= 0 && row >= 0 && col < width && row < height;
  }
  // The cell's value; kUnknownCell outside the grid.
  int8_t at(int col, int row) const {
    return inBounds(col, row) ? cells[static_cast<size_t>(row) * width + col] : kUnknownCell;
  }
};

}  // namespace mbot::common
