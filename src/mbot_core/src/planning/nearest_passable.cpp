#include "mbot_core/planning/nearest_passable.h"

#include <cmath>
#include <limits>

namespace mbot::planning {

bool nearestPassableCell(const ObstacleDistanceGrid& grid, const Cell& cell, double radius_m,
                         double min_clearance_m, Cell* out) {
  if (isPassable(grid, cell.col, cell.row, min_clearance_m)) {
    *out = cell;
    return true;
  }
  if (!(radius_m >= 0.0) || grid.width() <= 0 || grid.height() <= 0) return false;
  const double res = grid.resolutionM();
  const int r = static_cast<int>(std::floor(radius_m / res + 1e-9));
  const long r2 = static_cast<long>(std::floor((radius_m / res) * (radius_m / res) + 1e-9));
  long best_d2 = std::numeric_limits<long>::max();
  float best_clear = -1.0f;
  bool found = false;
  for (int dr = -r; dr <= r; ++dr) {
    for (int dc = -r; dc <= r; ++dc) {
      const long d2 = static_cast<long>(dr) * dr + static_cast<long>(dc) * dc;
      if (d2 > r2 || d2 > best_d2) continue;
      const int c = cell.col + dc;
      const int w = cell.row + dr;
      if (!isPassable(grid, c, w, min_clearance_m)) continue;
      const float clear = grid.distanceM(c, w);
      // Rows, then columns, are scanned in increasing order: a later equal candidate never wins
      // the last tie-break, so only a strictly nearer or strictly clearer one replaces the best.
      if (d2 < best_d2 || clear > best_clear) {
        best_d2 = d2;
        best_clear = clear;
        *out = Cell{c, w};
        found = true;
      }
    }
  }
  return found;
}

}  // namespace mbot::planning
