#include "mbot_core/planning/test_grids.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>

namespace mbot::planning {
namespace {

constexpr int kN = 200;  // cells per side
constexpr double kResolutionM = 0.05;
constexpr double kOriginM = -5.0;

common::OccupancyMap makeMap(int8_t value) {
  common::OccupancyMap m;
  m.width = m.height = kN;
  m.resolution_m = kResolutionM;
  m.origin_x_m = m.origin_y_m = kOriginM;
  m.cells.assign(static_cast<size_t>(kN) * kN, value);
  return m;
}

void setCell(common::OccupancyMap* m, int col, int row, int8_t value) {
  if (m->inBounds(col, row)) m->cells[static_cast<size_t>(row) * m->width + col] = value;
}

// Cells col0..col1 x row0..row1 (inclusive).
void fillBox(common::OccupancyMap* m, int col0, int row0, int col1, int row1,
             int8_t value = common::kOccupiedCell) {
  for (int r = row0; r <= row1; ++r) {
    for (int c = col0; c <= col1; ++c) setCell(m, c, r, value);
  }
}

// The one-cell outline of the box col0..col1 x row0..row1.
void outlineBox(common::OccupancyMap* m, int col0, int row0, int col1, int row1) {
  fillBox(m, col0, row0, col1, row0);
  fillBox(m, col0, row1, col1, row1);
  fillBox(m, col0, row0, col0, row1);
  fillBox(m, col1, row0, col1, row1);
}

void arenaWalls(common::OccupancyMap* m) { outlineBox(m, 0, 0, kN - 1, kN - 1); }

// Centre of cell (col, row) of the generated geometry (also off the map).
WorldPoint at(int col, int row) {
  return {kOriginM + (col + 0.5) * kResolutionM, kOriginM + (row + 0.5) * kResolutionM};
}

TestGridQuery query(int c0, int r0, int c1, int r1, PlanStatus expected, const char* what) {
  return {at(c0, r0), at(c1, r1), expected, what};
}

TestGrid emptyGrid() {
  TestGrid g{"empty", makeMap(common::kFreeCell), {}};
  g.queries = {
      query(20, 100, 180, 100, PlanStatus::kOk, "left to right"),
      query(100, 20, 100, 180, PlanStatus::kOk, "bottom to top"),
      query(20, 20, 180, 180, PlanStatus::kOk, "corner to corner"),
      query(0, 0, 199, 199, PlanStatus::kOk, "first cell to last cell"),
      query(100, 100, 100, 100, PlanStatus::kOk, "start == goal"),
      query(100, 100, 500, 100, PlanStatus::kGoalOffMap, "goal 20 m right of the centre"),
      query(-300, 100, 100, 100, PlanStatus::kStartOffMap, "start 20 m left of the centre"),
  };
  return g;
}

TestGrid filledGrid() {
  TestGrid g{"filled", makeMap(common::kOccupiedCell), {}};
  g.queries = {
      query(20, 100, 180, 100, PlanStatus::kStartInObstacle, "left to right"),
      query(100, 20, 100, 180, PlanStatus::kStartInObstacle, "bottom to top"),
      query(20, 20, 180, 180, PlanStatus::kStartInObstacle, "corner to corner"),
      query(100, 100, 100, 300, PlanStatus::kGoalOffMap, "goal off the map"),
      query(-100, 100, 100, 100, PlanStatus::kStartOffMap, "start off the map"),
  };
  return g;
}

// An arena split by a 0.2 m wall (columns 98..101) with a gap of `gap_cells` rows centred on
// row 100.
common::OccupancyMap constrictionMap(int gap_cells) {
  common::OccupancyMap m = makeMap(common::kFreeCell);
  arenaWalls(&m);
  const int gap0 = 100 - gap_cells / 2;
  fillBox(&m, 98, 0, 101, gap0 - 1);
  fillBox(&m, 98, gap0 + gap_cells, 101, kN - 1);
  return m;
}

TestGrid narrowGrid() {
  // Gap rows 97..102 (0.3 m). A room in the right half (walls 140..179) whose only opening
  // is a 2-cell (0.1 m) slit in its left wall: its cells are at most 0.05 m from a wall.
  TestGrid g{"narrow", constrictionMap(6), {}};
  outlineBox(&g.map, 140, 140, 179, 179);
  fillBox(&g.map, 140, 159, 140, 160, common::kFreeCell);
  g.queries = {
      query(50, 50, 150, 50, PlanStatus::kOk, "bottom left to bottom right through the gap"),
      query(50, 150, 150, 100, PlanStatus::kOk, "top left to the right half"),
      query(20, 100, 180, 100, PlanStatus::kOk, "straight through the gap"),
      query(99, 99, 20, 180, PlanStatus::kOk, "start in the gap"),
      query(150, 120, 120, 185, PlanStatus::kOk, "around the room, right half only"),
      query(50, 100, 160, 160, PlanStatus::kUnreachable, "into the room behind a 0.1 m slit"),
      query(50, 50, 99, 50, PlanStatus::kGoalInObstacle, "goal in the wall"),
      query(50, 50, 97, 50, PlanStatus::kGoalInObstacle, "goal 0.05 m from the wall"),
      query(100, 30, 50, 50, PlanStatus::kStartInObstacle, "start in the wall"),
  };
  return g;
}

TestGrid wideGrid() {
  // Gap rows 90..109 (1 m). A closed box (walls 130..169 x 30..69) in the right half.
  TestGrid g{"wide", constrictionMap(20), {}};
  outlineBox(&g.map, 130, 30, 169, 69);
  g.queries = {
      query(50, 50, 150, 150, PlanStatus::kOk, "bottom left to top right through the gap"),
      query(50, 150, 150, 100, PlanStatus::kOk, "top left to the right half"),
      query(20, 100, 180, 100, PlanStatus::kOk, "straight through the gap"),
      query(60, 180, 180, 20, PlanStatus::kOk, "top left corner to bottom right corner"),
      query(150, 50, 20, 20, PlanStatus::kUnreachable, "start in the closed box"),
      query(20, 20, 150, 50, PlanStatus::kUnreachable, "goal in the closed box"),
      query(50, 50, 100, 150, PlanStatus::kGoalInObstacle, "goal in the wall"),
      query(130, 50, 50, 50, PlanStatus::kStartInObstacle, "start in the box wall"),
  };
  return g;
}

TestGrid convexGrid() {
  TestGrid g{"convex", makeMap(common::kFreeCell), {}};
  arenaWalls(&g.map);
  // Disc: centre cell (70, 120), radius 30 cells (1.5 m), by cell centre.
  for (int r = 0; r < kN; ++r) {
    for (int c = 0; c < kN; ++c) {
      const int dc = c - 70;
      const int dr = r - 120;
      if (dc * dc + dr * dr <= 30 * 30) setCell(&g.map, c, r, common::kOccupiedCell);
    }
  }
  // Triangle with corners (120, 110), (180, 110), (150, 170): inside all three edges.
  const int tri[3][2] = {{120, 110}, {180, 110}, {150, 170}};
  for (int r = 0; r < kN; ++r) {
    for (int c = 0; c < kN; ++c) {
      bool inside = true;
      for (int k = 0; k < 3; ++k) {
        const int* a = tri[k];
        const int* b = tri[(k + 1) % 3];
        const long cross = static_cast<long>(b[0] - a[0]) * (r - a[1]) -
                           static_cast<long>(b[1] - a[1]) * (c - a[0]);
        if (cross < 0) inside = false;  // corners are counter-clockwise
      }
      if (inside) setCell(&g.map, c, r, common::kOccupiedCell);
    }
  }
  // Rectangle 1.5 m x 1 m.
  fillBox(&g.map, 120, 30, 149, 49);
  g.queries = {
      query(70, 60, 70, 180, PlanStatus::kOk, "around the disc"),
      query(20, 20, 180, 180, PlanStatus::kOk, "corner to corner"),
      query(20, 120, 180, 60, PlanStatus::kOk, "left of the disc to right of the rectangle"),
      query(150, 20, 150, 185, PlanStatus::kOk, "past the rectangle and the triangle"),
      query(105, 100, 150, 100, PlanStatus::kOk, "between the disc and the triangle"),
      query(70, 120, 180, 180, PlanStatus::kStartInObstacle, "start in the disc"),
      query(20, 20, 135, 40, PlanStatus::kGoalInObstacle, "goal in the rectangle"),
      query(20, 20, 70, 151, PlanStatus::kGoalInObstacle, "goal 0.05 m from the disc"),
      query(20, 20, 150, 130, PlanStatus::kGoalInObstacle, "goal in the triangle"),
  };
  return g;
}

TestGrid mazeGrid() {
  TestGrid g{"maze", makeMap(common::kFreeCell), {}};
  constexpr int kCells = 20;          // maze cells per side
  constexpr int kSize = kN / kCells;  // 10 grid cells = 0.5 m
  // Walls on the lattice k * kSize and along the far edges.
  for (int i = 0; i < kN; ++i) {
    for (int k = 0; k < kN; k += kSize) {
      setCell(&g.map, k, i, common::kOccupiedCell);
      setCell(&g.map, i, k, common::kOccupiedCell);
    }
    setCell(&g.map, kN - 1, i, common::kOccupiedCell);
    setCell(&g.map, i, kN - 1, common::kOccupiedCell);
  }
  // Opens the wall between 4-neighbouring maze cells (cx, cy) and (nx, ny).
  const auto open = [&g](int cx, int cy, int nx, int ny) {
    if (nx != cx) {
      const int col = std::max(cx, nx) * kSize;
      fillBox(&g.map, col, cy * kSize + 1, col, (cy + 1) * kSize - 1, common::kFreeCell);
    } else {
      const int row = std::max(cy, ny) * kSize;
      fillBox(&g.map, cx * kSize + 1, row, (cx + 1) * kSize - 1, row, common::kFreeCell);
    }
  };
  // Recursive backtracker from maze cell (0, 0). rng() % n instead of a distribution class:
  // std::mt19937's output is fixed by the standard, the distributions' are not.
  std::mt19937 rng(1);
  std::vector<char> seen(kCells * kCells, 0);
  std::vector<std::pair<int, int>> stack{{0, 0}};
  seen[0] = 1;
  // Maze cell (19, 19) is left out, so its walls stay closed: a sealed corner cell (the other
  // 399 still form one perfect maze, a grid without a corner being connected).
  seen[kCells * kCells - 1] = 1;
  const int d[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  while (!stack.empty()) {
    const auto [cx, cy] = stack.back();
    std::vector<std::pair<int, int>> next;
    for (const auto& v : d) {
      const int nx = cx + v[0];
      const int ny = cy + v[1];
      if (nx >= 0 && ny >= 0 && nx < kCells && ny < kCells && !seen[ny * kCells + nx]) {
        next.push_back({nx, ny});
      }
    }
    if (next.empty()) {
      stack.pop_back();
      continue;
    }
    const auto [nx, ny] = next[rng() % next.size()];
    seen[ny * kCells + nx] = 1;
    open(cx, cy, nx, ny);
    stack.push_back({nx, ny});
  }
  // Maze cell centres: grid cell (i * 10 + 5, j * 10 + 5), 0.25 m from the walls.
  const auto mc = [](int i, int j, int k, int l, PlanStatus expected, const char* what) {
    return query(i * kSize + 5, j * kSize + 5, k * kSize + 5, l * kSize + 5, expected, what);
  };
  g.queries = {
      mc(0, 0, 18, 18, PlanStatus::kOk, "bottom left to top right"),
      mc(0, 19, 19, 0, PlanStatus::kOk, "top left to bottom right"),
      mc(10, 10, 0, 0, PlanStatus::kOk, "centre to bottom left"),
      mc(3, 7, 15, 4, PlanStatus::kOk, "across the maze"),
      mc(5, 5, 5, 6, PlanStatus::kOk, "neighbouring maze cells"),
      mc(0, 0, 19, 19, PlanStatus::kUnreachable, "goal in the sealed corner cell"),
      query(5, 5, 100, 100, PlanStatus::kGoalInObstacle, "goal on a wall post"),
      query(0, 0, 5, 5, PlanStatus::kStartInObstacle, "start in the outer wall"),
  };
  return g;
}

bool isObstacleCell(const common::OccupancyMap& map, const ObstacleDistanceOptions& o, int col,
                    int row) {
  if (!map.inBounds(col, row)) return false;
  const int v = map.at(col, row);
  return v < 0 ? o.unknown_is_obstacle : v >= o.occupied_threshold;
}

// On the map, not an obstacle, and no obstacle cell centre closer than min_clearance_m (brute
// force over the square of cells that could be that close).
bool isSafe(const common::OccupancyMap& map, const ObstacleDistanceOptions& o,
            double min_clearance_m, int col, int row) {
  if (!map.inBounds(col, row) || isObstacleCell(map, o, col, row)) return false;
  const int reach = static_cast<int>(std::ceil(min_clearance_m / map.resolution_m));
  for (int dr = -reach; dr <= reach; ++dr) {
    for (int dc = -reach; dc <= reach; ++dc) {
      if (!isObstacleCell(map, o, col + dc, row + dr)) continue;
      if (std::hypot(dc, dr) * map.resolution_m + 1e-6 < min_clearance_m) return false;
    }
  }
  return true;
}

std::string cellText(const Cell& c) {
  return "(" + std::to_string(c.col) + ", " + std::to_string(c.row) + ")";
}

// World point -> continuous grid coordinates (cell (c, r) is the square [c, c+1) x [r, r+1)).
void toGrid(const common::OccupancyMap& map, const WorldPoint& p, double* u, double* v) {
  const double dx = p.x_m - map.origin_x_m;
  const double dy = p.y_m - map.origin_y_m;
  const double c = std::cos(map.origin_yaw_rad);
  const double s = std::sin(map.origin_yaw_rad);
  *u = (c * dx + s * dy) / map.resolution_m;
  *v = (-s * dx + c * dy) / map.resolution_m;
}

Cell cellOf(const common::OccupancyMap& map, const WorldPoint& p) {
  double u = 0.0;
  double v = 0.0;
  toGrid(map, p, &u, &v);
  return {static_cast<int>(std::floor(u)), static_cast<int>(std::floor(v))};
}

// Whether segment (u0, v0)-(u1, v1) meets the closed square [c, c+1] x [r, r+1] grown by eps
// (Liang-Barsky clipping).
bool segmentTouchesCell(double u0, double v0, double u1, double v1, int c, int r) {
  constexpr double kEps = 1e-9;
  double t0 = 0.0;
  double t1 = 1.0;
  const double p[4] = {-(u1 - u0), u1 - u0, -(v1 - v0), v1 - v0};
  const double q[4] = {u0 - (c - kEps), (c + 1 + kEps) - u0, v0 - (r - kEps), (r + 1 + kEps) - v0};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0.0) {
      if (q[k] < 0.0) return false;
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

std::vector<TestGrid> makeTestGrids() {
  std::vector<TestGrid> grids;
  grids.push_back(emptyGrid());
  grids.push_back(filledGrid());
  grids.push_back(narrowGrid());
  grids.push_back(wideGrid());
  grids.push_back(convexGrid());
  grids.push_back(mazeGrid());
  return grids;
}

std::string checkPlannedPath(const common::OccupancyMap& map,
                             const ObstacleDistanceOptions& obstacle_options,
                             double min_clearance_m, const Cell& start, const Cell& goal,
                             const std::vector<Cell>& cells,
                             const std::vector<WorldPoint>& waypoints) {
  const auto safe = [&](int col, int row) {
    return isSafe(map, obstacle_options, min_clearance_m, col, row);
  };
  if (cells.empty()) return "empty cell path";
  if (cells.front() != start) {
    return "cell path starts at " + cellText(cells.front()) + ", not at " + cellText(start);
  }
  if (cells.back() != goal) {
    return "cell path ends at " + cellText(cells.back()) + ", not at " + cellText(goal);
  }
  for (size_t i = 0; i < cells.size(); ++i) {
    const Cell& c = cells[i];
    if (!safe(c.col, c.row)) {
      return "cell " + std::to_string(i) + " " + cellText(c) + " is closer than the clearance " +
             "to an obstacle (or off the map)";
    }
    if (i == 0) continue;
    const Cell& p = cells[i - 1];
    const int dc = c.col - p.col;
    const int dr = c.row - p.row;
    if (std::abs(dc) > 1 || std::abs(dr) > 1 || (dc == 0 && dr == 0)) {
      return "step " + cellText(p) + " -> " + cellText(c) + " is not one 8-connected move";
    }
    if (dc != 0 && dr != 0 && (!safe(p.col + dc, p.row) || !safe(p.col, p.row + dr))) {
      return "diagonal step " + cellText(p) + " -> " + cellText(c) + " cuts an unsafe corner";
    }
  }
  if (waypoints.empty()) return "no waypoints";
  if (cellOf(map, waypoints.front()) != start) return "first waypoint is not in the start cell";
  if (cellOf(map, waypoints.back()) != goal) return "last waypoint is not in the goal cell";
  for (size_t i = 0; i + 1 < waypoints.size(); ++i) {
    double u0 = 0.0;
    double v0 = 0.0;
    double u1 = 0.0;
    double v1 = 0.0;
    toGrid(map, waypoints[i], &u0, &v0);
    toGrid(map, waypoints[i + 1], &u1, &v1);
    const int c0 = static_cast<int>(std::floor(std::min(u0, u1))) - 1;
    const int c1 = static_cast<int>(std::floor(std::max(u0, u1))) + 1;
    const int r0 = static_cast<int>(std::floor(std::min(v0, v1))) - 1;
    const int r1 = static_cast<int>(std::floor(std::max(v0, v1))) + 1;
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        if (segmentTouchesCell(u0, v0, u1, v1, c, r) && !safe(c, r)) {
          return "segment " + std::to_string(i) + " (" + cellText(cellOf(map, waypoints[i])) +
                 " -> " + cellText(cellOf(map, waypoints[i + 1])) + ") touches cell " +
                 cellText({c, r}) + ", closer than the clearance to an obstacle (or off the map)";
        }
      }
    }
  }
  return "";
}

}  // namespace mbot::planning
