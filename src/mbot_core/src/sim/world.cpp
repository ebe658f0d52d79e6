#include "mbot_core/sim/world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mbot::sim {
namespace {

// Grid lines crossed within this many cells of each other count as a corner pass-through, so
// rays at 45 deg (whose cos and sin differ in the last bit) treat corners consistently.
constexpr double kCornerTolerance = 1e-9;

}  // namespace

std::string World::validateMap(const common::OccupancyMap& map) {
  if (map.width <= 0 || map.height <= 0) return "map has no cells";
  if (map.cells.size() != static_cast<size_t>(map.width) * map.height) {
    return "map size " + std::to_string(map.width) + "x" + std::to_string(map.height) +
           " does not match its " + std::to_string(map.cells.size()) + " cells";
  }
  if (!std::isfinite(map.resolution_m) || !(map.resolution_m > 0.0)) {
    return "map resolution must be finite and > 0";
  }
  if (!std::isfinite(map.origin_x_m) || !std::isfinite(map.origin_y_m) ||
      !std::isfinite(map.origin_yaw_rad)) {
    return "map origin must be finite";
  }
  return "";
}

World::World(common::OccupancyMap map) : map_(std::move(map)) {
  const std::string error = validateMap(map_);
  if (!error.empty()) throw std::invalid_argument("World: " + error);
  solid_.resize(map_.cells.size());
  for (size_t i = 0; i < map_.cells.size(); ++i) {
    solid_[i] = (map_.cells[i] < 0 || map_.cells[i] >= kSolidMinValue) ? 1 : 0;
  }
  cos_yaw_ = std::cos(map_.origin_yaw_rad);
  sin_yaw_ = std::sin(map_.origin_yaw_rad);
}

void World::toGrid(double x, double y, double* u, double* v) const {
  const double dx = x - map_.origin_x_m;
  const double dy = y - map_.origin_y_m;
  *u = (cos_yaw_ * dx + sin_yaw_ * dy) / map_.resolution_m;
  *v = (-sin_yaw_ * dx + cos_yaw_ * dy) / map_.resolution_m;
}

bool World::worldToCell(double x, double y, int* col, int* row) const {
  double u = 0.0;
  double v = 0.0;
  toGrid(x, y, &u, &v);
  // Clamp before the cast so far-away or non-finite points cannot overflow an int.
  const double lim = 1e9;
  const double fu = std::floor(u);
  const double fv = std::floor(v);
  *col = std::isfinite(fu) ? static_cast<int>(std::clamp(fu, -lim, lim)) : -1;
  *row = std::isfinite(fv) ? static_cast<int>(std::clamp(fv, -lim, lim)) : -1;
  return map_.inBounds(*col, *row);
}

void World::cellToWorld(int col, int row, double* x, double* y) const {
  const double lx = (col + 0.5) * map_.resolution_m;
  const double ly = (row + 0.5) * map_.resolution_m;
  *x = map_.origin_x_m + cos_yaw_ * lx - sin_yaw_ * ly;
  *y = map_.origin_y_m + sin_yaw_ * lx + cos_yaw_ * ly;
}

bool World::cellSolid(int col, int row) const {
  if (!map_.inBounds(col, row)) return true;
  return solid_[static_cast<size_t>(row) * map_.width + col] != 0;
}

bool World::occupied(double x, double y) const {
  int col = 0;
  int row = 0;
  if (!worldToCell(x, y, &col, &row)) return true;
  return cellSolid(col, row);
}

double World::castRay(double x, double y, double angle_rad, double max_range_m) const {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(angle_rad) ||
      std::isnan(max_range_m)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (!(max_range_m > 0.0)) return 0.0;
  double u = 0.0;
  double v = 0.0;
  toGrid(x, y, &u, &v);
  const double a = angle_rad - map_.origin_yaw_rad;
  const double dx = std::cos(a);
  const double dy = std::sin(a);
  // A start outside the grid is in a solid cell: 0. Clamping keeps the casts defined.
  if (!(std::fabs(u) < 1e9 && std::fabs(v) < 1e9)) return 0.0;
  int cx = static_cast<int>(std::floor(u));
  int cy = static_cast<int>(std::floor(v));
  // On a cell edge, start in the cell the ray goes into.
  if (dx < 0.0 && u == cx) --cx;
  if (dy < 0.0 && v == cy) --cy;
  if (cellSolid(cx, cy)) return 0.0;
  const int sx = dx > 0.0 ? 1 : (dx < 0.0 ? -1 : 0);
  const int sy = dy > 0.0 ? 1 : (dy < 0.0 ? -1 : 0);
  const double inf = std::numeric_limits<double>::infinity();
  const double t_limit = max_range_m / map_.resolution_m;  // in cells
  while (true) {
    // Parameter (cells travelled) at the next vertical / horizontal grid line, computed from
    // scratch each time so no rounding accumulates along long rays.
    const double tx = sx > 0 ? (cx + 1 - u) / dx : (sx < 0 ? (cx - u) / dx : inf);
    const double ty = sy > 0 ? (cy + 1 - v) / dy : (sy < 0 ? (cy - v) / dy : inf);
    const double t = std::min(tx, ty);
    if (t >= t_limit) return max_range_m;
    if (tx < ty - kCornerTolerance) {
      cx += sx;
    } else if (ty < tx - kCornerTolerance) {
      cy += sy;
    } else {
      // Through a corner: the ray touches both side cells there.
      if (cellSolid(cx + sx, cy) || cellSolid(cx, cy + sy)) return t * map_.resolution_m;
      cx += sx;
      cy += sy;
    }
    if (cellSolid(cx, cy)) return t * map_.resolution_m;
  }
}

bool World::discCollides(double x, double y, double radius_m) const {
  double u = 0.0;
  double v = 0.0;
  toGrid(x, y, &u, &v);
  if (!(std::fabs(u) < 1e9 && std::fabs(v) < 1e9) || std::isnan(radius_m)) return true;
  const double rr = std::max(0.0, radius_m) / map_.resolution_m;
  const int c0 = static_cast<int>(std::floor(u - rr));
  const int c1 = static_cast<int>(std::floor(u + rr));
  const int r0 = static_cast<int>(std::floor(v - rr));
  const int r1 = static_cast<int>(std::floor(v + rr));
  for (int row = r0; row <= r1; ++row) {
    for (int col = c0; col <= c1; ++col) {
      if (!cellSolid(col, row)) continue;
      const double qx = std::clamp(u, static_cast<double>(col), col + 1.0);
      const double qy = std::clamp(v, static_cast<double>(row), row + 1.0);
      const double d2 = (qx - u) * (qx - u) + (qy - v) * (qy - v);
      // A point disc (radius 0) collides only when its centre is in a solid cell.
      if (d2 < rr * rr ||
          (col == static_cast<int>(std::floor(u)) && row == static_cast<int>(std::floor(v)))) {
        return true;
      }
    }
  }
  return false;
}

}  // namespace mbot::sim
