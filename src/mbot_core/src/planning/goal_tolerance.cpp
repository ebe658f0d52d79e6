#include "mbot_core/planning/goal_tolerance.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace mbot::planning {

std::vector<planning::WorldPoint> goalCandidates(const planning::ObstacleDistanceGrid& grid,
                                                 const planning::WorldPoint& goal,
                                                 double tolerance_m, double min_clearance_m,
                                                 std::size_t max_cells) {
  std::vector<planning::WorldPoint> out;
  if (!(tolerance_m > 0.0) || !std::isfinite(tolerance_m) || !std::isfinite(goal.x_m) ||
      !std::isfinite(goal.y_m) || grid.width() <= 0 || grid.height() <= 0 || max_cells == 0) {
    return out;
  }
  // Cells of the grid whose centre may be inside the square; the exact test is on the centre.
  const double res = grid.resolutionM();
  int col0 = 0;
  int row0 = 0;
  grid.worldToCell(goal.x_m, goal.y_m, &col0, &row0);
  // +1: a rotated map origin moves the square's corners by up to a cell more.
  const int r = static_cast<int>(std::ceil(tolerance_m * std::sqrt(2.0) / res)) + 1;
  struct Candidate {
    long long d2;  // squared distance in 1e-6 cell^2 steps (ties survive rounding)
    int row;
    int col;
    planning::WorldPoint p;
  };
  std::vector<Candidate> found;
  for (int row = std::max(0, row0 - r); row <= std::min(grid.height() - 1, row0 + r); ++row) {
    for (int col = std::max(0, col0 - r); col <= std::min(grid.width() - 1, col0 + r); ++col) {
      planning::WorldPoint p;
      grid.cellToWorld(col, row, &p.x_m, &p.y_m);
      const double dx = p.x_m - goal.x_m;
      const double dy = p.y_m - goal.y_m;
      if (std::abs(dx) > tolerance_m + 1e-9 || std::abs(dy) > tolerance_m + 1e-9) continue;
      if (!planning::isPassable(grid, col, row, min_clearance_m)) continue;
      found.push_back({std::llround((dx * dx + dy * dy) / (res * res) * 1e6), row, col, p});
    }
  }
  std::sort(found.begin(), found.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.d2, a.row, a.col) < std::tie(b.d2, b.row, b.col);
  });
  for (std::size_t i = 0; i < found.size() && i < max_cells; ++i) out.push_back(found[i].p);
  return out;
}

}  // namespace mbot::planning
