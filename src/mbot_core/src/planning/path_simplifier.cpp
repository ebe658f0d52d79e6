#include "mbot_core/planning/path_simplifier.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace mbot::planning {

std::string PathSimplifierOptions::validate(const std::string& prefix) const {
  if (!std::isfinite(min_clearance_m) || min_clearance_m < 0.0) {
    return prefix + "min_clearance_m must be finite and >= 0";
  }
  if (!std::isfinite(max_segment_length_m) || max_segment_length_m < 0.0) {
    return prefix + "max_segment_length_m must be finite and >= 0 (0 = no limit)";
  }
  return "";
}

bool hasLineOfSight(const ObstacleDistanceGrid& grid, const Cell& a, const Cell& b,
                    double min_clearance_m) {
  const int nx = std::abs(b.col - a.col);
  const int ny = std::abs(b.row - a.row);
  const int sx = b.col > a.col ? 1 : -1;
  const int sy = b.row > a.row ? 1 : -1;
  int x = a.col;
  int y = a.row;
  if (!isPassable(grid, x, y, min_clearance_m)) return false;
  // Walk the cells in the order the segment enters them: compare where it crosses the next
  // vertical and the next horizontal cell border (integer form of (ix + 0.5) / nx vs
  // (iy + 0.5) / ny).
  for (int ix = 0, iy = 0; ix < nx || iy < ny;) {
    const long long decision =
        static_cast<long long>(1 + 2 * ix) * ny - static_cast<long long>(1 + 2 * iy) * nx;
    if (decision == 0) {
      // Exactly through a corner: both cells beside it must be passable.
      if (!isPassable(grid, x + sx, y, min_clearance_m) ||
          !isPassable(grid, x, y + sy, min_clearance_m)) {
        return false;
      }
      x += sx;
      y += sy;
      ++ix;
      ++iy;
    } else if (decision < 0) {
      x += sx;
      ++ix;
    } else {
      y += sy;
      ++iy;
    }
    if (!isPassable(grid, x, y, min_clearance_m)) return false;
  }
  return true;
}

std::vector<Cell> simplifyCells(const std::vector<Cell>& path, const ObstacleDistanceGrid& grid,
                                double min_clearance_m) {
  if (path.size() <= 2) return path;
  // 1. Keep the turning points only.
  std::vector<Cell> turns;
  turns.push_back(path.front());
  for (size_t i = 1; i + 1 < path.size(); ++i) {
    const int dc0 = path[i].col - path[i - 1].col;
    const int dr0 = path[i].row - path[i - 1].row;
    const int dc1 = path[i + 1].col - path[i].col;
    const int dr1 = path[i + 1].row - path[i].row;
    // Cross product 0 and same direction = straight on (A* steps are unit moves, but accept
    // any input).
    const bool straight = dc0 * dr1 - dr0 * dc1 == 0 && dc0 * dc1 + dr0 * dr1 > 0;
    if (!straight) turns.push_back(path[i]);
  }
  turns.push_back(path.back());

  // 2. Greedy line-of-sight shortcuts.
  std::vector<Cell> out;
  out.push_back(turns.front());
  size_t anchor = 0;
  const size_t last = turns.size() - 1;
  while (anchor < last) {
    size_t next = anchor + 1;
    while (next < last && hasLineOfSight(grid, turns[anchor], turns[next + 1], min_clearance_m)) {
      ++next;
    }
    out.push_back(turns[next]);
    anchor = next;
  }
  return out;
}

std::vector<WorldPoint> simplifyPath(const std::vector<Cell>& path,
                                     const ObstacleDistanceGrid& grid,
                                     const PathSimplifierOptions& options) {
  const std::string error = options.validate("PathSimplifierOptions.");
  if (!error.empty()) throw std::invalid_argument(error);
  const std::vector<Cell> cells = simplifyCells(path, grid, options.min_clearance_m);
  std::vector<WorldPoint> out;
  out.reserve(cells.size());
  for (size_t k = 0; k < cells.size(); ++k) {
    WorldPoint p;
    grid.cellToWorld(cells[k].col, cells[k].row, &p.x_m, &p.y_m);
    if (k > 0 && options.max_segment_length_m > 0.0) {
      const WorldPoint q = out.back();
      const double len = std::hypot(p.x_m - q.x_m, p.y_m - q.y_m);
      const int parts = static_cast<int>(std::ceil(len / options.max_segment_length_m - 1e-9));
      for (int s = 1; s < parts; ++s) {
        const double t = static_cast<double>(s) / parts;
        out.push_back({q.x_m + t * (p.x_m - q.x_m), q.y_m + t * (p.y_m - q.y_m)});
      }
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace mbot::planning
