#include "mbot_core/planning/obstacle_distance_grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mbot_core/common/distance_transform.h"

namespace mbot::planning {

std::string ObstacleDistanceOptions::validate(const std::string& prefix) const {
  if (occupied_threshold < 1 || occupied_threshold > 100) {
    return prefix + "occupied_threshold must be in [1, 100]";
  }
  if (!std::isfinite(max_distance_m) || max_distance_m <= 0.0) {
    return prefix + "max_distance_m must be finite and > 0";
  }
  return "";
}

ObstacleDistanceGrid::ObstacleDistanceGrid(const ObstacleDistanceOptions& options)
    : options_(options) {
  const std::string error = options_.validate("ObstacleDistanceOptions.");
  if (!error.empty()) throw std::invalid_argument(error);
}

ObstacleDistanceGrid::ObstacleDistanceGrid(const common::OccupancyMap& map,
                                           const ObstacleDistanceOptions& options)
    : ObstacleDistanceGrid(options) {
  setMap(map);
}

void ObstacleDistanceGrid::setMap(const common::OccupancyMap& map) {
  if (map.width < 0 || map.height < 0 ||
      map.cells.size() != static_cast<size_t>(map.width) * static_cast<size_t>(map.height)) {
    throw std::invalid_argument(
        "ObstacleDistanceGrid: map cells.size() " + std::to_string(map.cells.size()) +
        " != width " + std::to_string(map.width) + " * height " + std::to_string(map.height));
  }
  if (!std::isfinite(map.resolution_m) || map.resolution_m <= 0.0) {
    throw std::invalid_argument("ObstacleDistanceGrid: map resolution_m must be finite and > 0");
  }
  if (!std::isfinite(map.origin_x_m) || !std::isfinite(map.origin_y_m) ||
      !std::isfinite(map.origin_yaw_rad)) {
    throw std::invalid_argument("ObstacleDistanceGrid: map origin must be finite");
  }
  width_ = map.width;
  height_ = map.height;
  resolution_m_ = map.resolution_m;
  origin_x_m_ = map.origin_x_m;
  origin_y_m_ = map.origin_y_m;
  origin_yaw_rad_ = map.origin_yaw_rad;
  cos_yaw_ = std::cos(origin_yaw_rad_);
  sin_yaw_ = std::sin(origin_yaw_rad_);

  const size_t n = map.cells.size();
  obstacle_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const int v = map.cells[i];
    obstacle_[i] = v < 0 ? options_.unknown_is_obstacle : v >= options_.occupied_threshold;
  }
  // The cap in cells is rounded up so that every distance below max_distance_m is exact; the
  // result is then clamped to max_distance_m.
  const double cap_cells_d = std::ceil(options_.max_distance_m / resolution_m_) + 1.0;
  const int cap_cells = static_cast<int>(std::min(cap_cells_d, 1.0e6));
  const std::vector<float> sq =
      n == 0 ? std::vector<float>()
             : common::squaredDistanceTransform(obstacle_, width_, height_, cap_cells);
  distance_m_.resize(n);
  const float max_d = static_cast<float>(options_.max_distance_m);
  for (size_t i = 0; i < n; ++i) {
    const double d = std::sqrt(static_cast<double>(sq[i])) * resolution_m_;
    distance_m_[i] = std::min(static_cast<float>(d), max_d);
  }
}

bool ObstacleDistanceGrid::worldToCell(double x_m, double y_m, int* col, int* row) const {
  const double dx = x_m - origin_x_m_;
  const double dy = y_m - origin_y_m_;
  // Rotate into the grid frame (inverse of the origin yaw).
  const double gx = (cos_yaw_ * dx + sin_yaw_ * dy) / resolution_m_;
  const double gy = (-sin_yaw_ * dx + cos_yaw_ * dy) / resolution_m_;
  if (!std::isfinite(gx) || !std::isfinite(gy) || std::abs(gx) > 1e9 || std::abs(gy) > 1e9) {
    *col = -1;
    *row = -1;
    return false;
  }
  *col = static_cast<int>(std::floor(gx));
  *row = static_cast<int>(std::floor(gy));
  return inBounds(*col, *row);
}

void ObstacleDistanceGrid::cellToWorld(int col, int row, double* x_m, double* y_m) const {
  const double gx = (col + 0.5) * resolution_m_;
  const double gy = (row + 0.5) * resolution_m_;
  *x_m = origin_x_m_ + cos_yaw_ * gx - sin_yaw_ * gy;
  *y_m = origin_y_m_ + sin_yaw_ * gx + cos_yaw_ * gy;
}

}  // namespace mbot::planning
