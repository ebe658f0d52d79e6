// The simulator's static world: an occupancy grid seen as solid walls.
//
// A cell is solid when it is unknown (< 0) or its value is >= kSolidMinValue (so a map_server
// trinary map's 100 is solid and 0 is free); everything outside the grid is solid too, so the
// robot cannot leave the map and rays end at its border. The map's origin (x, y, yaw) places
// the grid in the world frame, as in nav_msgs/OccupancyGrid.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/geometry/pose2d.h"

namespace mbot::sim {

class World {
 public:
  static constexpr int kSolidMinValue = 50;

  // Empty when `map` can build a world, else what is wrong with it (size, resolution, origin).
  static std::string validateMap(const common::OccupancyMap& map);

  // Throws std::invalid_argument with validateMap()'s message for an inconsistent map
  // (a programmer error: loadMap() only returns consistent maps).
  explicit World(common::OccupancyMap map);

  const common::OccupancyMap& map() const { return map_; }

  // The cell holding world point (x, y) (cells are half-open: [col, col+1) x [row, row+1)).
  // Returns false when the point is outside the grid (col/row are still set).
  bool worldToCell(double x, double y, int* col, int* row) const;
  // World coordinates of a cell's centre.
  void cellToWorld(int col, int row, double* x, double* y) const;

  bool cellSolid(int col, int row) const;
  // True when the cell holding (x, y) is solid (also outside the map or for non-finite input).
  bool occupied(double x, double y) const;

  // Distance (m) along the ray from (x, y) at world angle angle_rad to the boundary of the first
  // solid cell it enters, exact on the grid (Amanatides-Woo traversal); max_range_m when none is
  // entered within that distance. 0 when the start cell is solid. A ray starting on a cell edge
  // begins in the cell its direction points into; a ray through a cell corner (within 1e-9
  // cells) stops there if any cell touching that corner ahead of it is solid, so it cannot
  // slip through a diagonal wall. NaN for non-finite input; 0 for max_range_m <= 0.
  double castRay(double x, double y, double angle_rad, double max_range_m) const;

  // True when a disc of radius_m centred at (x, y) overlaps any solid cell (touching is not
  // overlapping).
  bool discCollides(double x, double y, double radius_m) const;
  bool discCollides(const geometry::Pose2D& pose, double radius_m) const {
    return discCollides(pose.x, pose.y, radius_m);
  }

 private:
  // World point -> continuous grid coordinates in cells.
  void toGrid(double x, double y, double* u, double* v) const;

  common::OccupancyMap map_;
  std::vector<uint8_t> solid_;
  double cos_yaw_;
  double sin_yaw_;
};

}  // namespace mbot::sim
