#include "mbot_core/navigation/frontiers.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace mbot::navigation {
namespace {

FrontierOptions validated(const FrontierOptions& options) {
  const std::string error = options.validate("");
  if (!error.empty()) throw std::invalid_argument(error);
  return options;
}

constexpr int kDx4[4] = {1, -1, 0, 0};
constexpr int kDy4[4] = {0, 0, 1, -1};

}  // namespace

WorldPoint cellCenter(const common::OccupancyMap& map, GridCell cell) {
  const double lx = (cell.col + 0.5) * map.resolution_m;
  const double ly = (cell.row + 0.5) * map.resolution_m;
  const double c = std::cos(map.origin_yaw_rad);
  const double s = std::sin(map.origin_yaw_rad);
  return WorldPoint{map.origin_x_m + c * lx - s * ly, map.origin_y_m + s * lx + c * ly};
}

GridCell worldToCell(const common::OccupancyMap& map, double x_m, double y_m) {
  const double dx = x_m - map.origin_x_m;
  const double dy = y_m - map.origin_y_m;
  const double c = std::cos(map.origin_yaw_rad);
  const double s = std::sin(map.origin_yaw_rad);
  const double lx = c * dx + s * dy;
  const double ly = -s * dx + c * dy;
  return GridCell{static_cast<int>(std::floor(lx / map.resolution_m)),
                  static_cast<int>(std::floor(ly / map.resolution_m))};
}

std::string FrontierOptions::validate(const std::string& prefix) const {
  std::ostringstream out;
  if (max_free_value < 0 || max_free_value > 99) {
    out << prefix << "max_free_value: must be in [0, 99], got " << max_free_value << "\n";
  }
  auto nonNegative = [&](const char* name, double v) {
    if (!(std::isfinite(v) && v >= 0.0))
      out << prefix << name << ": must be >= 0, got " << v << "\n";
  };
  nonNegative("min_frontier_length_m", min_frontier_length_m);
  nonNegative("start_search_radius_m", start_search_radius_m);
  nonNegative("default_clearance_m", default_clearance_m);
  if (wall_gap_cells < 0 || wall_gap_cells > 100) {
    out << prefix << "wall_gap_cells: must be in [0, 100], got " << wall_gap_cells << "\n";
  }
  if (!(std::isfinite(target_radius_m) && target_radius_m > 0.0)) {
    out << prefix << "target_radius_m: must be > 0, got " << target_radius_m << "\n";
  }
  return out.str();
}

const char* toString(FrontierStatus status) {
  switch (status) {
    case FrontierStatus::kOk:
      return "ok";
    case FrontierStatus::kInvalidMap:
      return "invalid_map";
    case FrontierStatus::kRobotOffMap:
      return "robot_off_map";
    case FrontierStatus::kNoFreeStartCell:
      return "no_free_start_cell";
  }
  return "unknown";
}

FrontierDetector::FrontierDetector(const FrontierOptions& options) : options_(validated(options)) {}

FrontierResult FrontierDetector::find(const common::OccupancyMap& map, double robot_x_m,
                                      double robot_y_m, const NavigablePredicate& navigable) const {
  FrontierResult result;
  if (map.width <= 0 || map.height <= 0 || !(map.resolution_m > 0.0) ||
      !std::isfinite(map.resolution_m) ||
      map.cells.size() != static_cast<size_t>(map.width) * static_cast<size_t>(map.height)) {
    result.status = FrontierStatus::kInvalidMap;
    result.message = "map is " + std::to_string(map.width) + "x" + std::to_string(map.height) +
                     " with " + std::to_string(map.cells.size()) + " cells, resolution " +
                     std::to_string(map.resolution_m);
    return result;
  }
  if (!std::isfinite(robot_x_m) || !std::isfinite(robot_y_m)) {
    result.status = FrontierStatus::kRobotOffMap;
    result.message = "robot position is not finite";
    return result;
  }
  const int w = map.width;
  const int h = map.height;
  const double res = map.resolution_m;
  const int8_t max_free = static_cast<int8_t>(options_.max_free_value);
  auto index = [w](int col, int row) { return static_cast<size_t>(row) * w + col; };
  auto isFree = [&](int col, int row) {
    const int8_t v = map.cells[index(col, row)];
    return v >= 0 && v <= max_free;
  };

  // Start cell: the robot's, else the nearest free cell within start_search_radius_m.
  const GridCell robot_cell = worldToCell(map, robot_x_m, robot_y_m);
  GridCell start = robot_cell;
  if (!map.inBounds(start.col, start.row) || !isFree(start.col, start.row)) {
    const int r = static_cast<int>(std::ceil(options_.start_search_radius_m / res));
    double best = std::numeric_limits<double>::infinity();
    for (int row = std::max(0, robot_cell.row - r); row <= std::min(h - 1, robot_cell.row + r);
         ++row) {
      for (int col = std::max(0, robot_cell.col - r); col <= std::min(w - 1, robot_cell.col + r);
           ++col) {
        if (!isFree(col, row)) continue;
        const WorldPoint c = cellCenter(map, GridCell{col, row});
        const double d = std::hypot(c.x - robot_x_m, c.y - robot_y_m);
        if (d <= options_.start_search_radius_m && d < best) {
          best = d;
          start = GridCell{col, row};
        }
      }
    }
    if (!std::isfinite(best)) {
      const bool off = !map.inBounds(robot_cell.col, robot_cell.row);
      result.status = off ? FrontierStatus::kRobotOffMap : FrontierStatus::kNoFreeStartCell;
      std::ostringstream msg;
      msg << "robot at (" << robot_x_m << ", " << robot_y_m << ") m is in cell (" << robot_cell.col
          << ", " << robot_cell.row << ")" << (off ? " off the map" : " which is not free")
          << " and no free cell lies within " << options_.start_search_radius_m << " m";
      result.message = msg.str();
      return result;
    }
    result.start_moved = true;
  }
  result.start_cell = start;

  // wall_gap_cells: an unknown cell in a run of at most wall_gap_cells unknown cells along its
  // wall line (the row for a vertical step dx == 0, the column for a horizontal one) with an
  // occupied cell at both ends hides nothing.
  const int gap = options_.wall_gap_cells;
  // Steps from (col, row) to the end of its unknown run in direction (sc, sr) when that end is
  // an occupied cell within `gap` steps, else 0.
  auto wallSteps = [&](int col, int row, int sc, int sr) {
    for (int i = 1; i <= gap; ++i) {
      const int c = col + i * sc;
      const int r = row + i * sr;
      if (!map.inBounds(c, r)) return 0;
      const int8_t v = map.cells[index(c, r)];
      if (v < 0) continue;          // unknown: the run goes on
      return v > max_free ? i : 0;  // occupied ends it well, free does not
    }
    return 0;
  };
  auto inWallGap = [&](int col, int row, int dx) {
    if (gap <= 0) return false;
    const int sc = dx == 0 ? 1 : 0;
    const int sr = dx == 0 ? 0 : 1;
    const int a = wallSteps(col, row, sc, sr);
    if (a == 0) return false;
    const int b = wallSteps(col, row, -sc, -sr);
    return b > 0 && a + b - 1 <= gap;
  };

  // Algorithm 4: 4-connected BFS over free cells, noting frontier cells as they are reached.
  std::vector<int> dist(static_cast<size_t>(w) * h, -1);
  std::vector<uint8_t> is_frontier(dist.size(), 0);
  std::vector<GridCell> frontier_cells;
  std::deque<GridCell> queue;
  dist[index(start.col, start.row)] = 0;
  queue.push_back(start);
  while (!queue.empty()) {
    const GridCell c = queue.front();
    queue.pop_front();
    ++result.reachable_cells;
    const int d = dist[index(c.col, c.row)];
    bool frontier = false;
    for (int k = 0; k < 4; ++k) {
      const int nc = c.col + kDx4[k];
      const int nr = c.row + kDy4[k];
      if (!map.inBounds(nc, nr)) continue;
      const size_t ni = index(nc, nr);
      if (map.cells[ni] < 0) {
        if (!inWallGap(nc, nr, kDx4[k])) frontier = true;
      } else if (dist[ni] < 0 && isFree(nc, nr)) {
        dist[ni] = d + 1;
        queue.push_back(GridCell{nc, nr});
      }
    }
    if (frontier) {
      is_frontier[index(c.col, c.row)] = 1;
      frontier_cells.push_back(c);
    }
  }

  // Group frontier cells, 8-connected.
  std::vector<uint8_t> grouped(dist.size(), 0);
  std::vector<Frontier> frontiers;
  for (const GridCell& seed : frontier_cells) {
    if (grouped[index(seed.col, seed.row)]) continue;
    Frontier f;
    std::deque<GridCell> grow{seed};
    grouped[index(seed.col, seed.row)] = 1;
    while (!grow.empty()) {
      const GridCell c = grow.front();
      grow.pop_front();
      f.cells.push_back(c);
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int nc = c.col + dc;
          const int nr = c.row + dr;
          if ((dc == 0 && dr == 0) || !map.inBounds(nc, nr)) continue;
          const size_t ni = index(nc, nr);
          if (is_frontier[ni] && !grouped[ni]) {
            grouped[ni] = 1;
            grow.push_back(GridCell{nc, nr});
          }
        }
      }
    }
    f.length_m = static_cast<double>(f.cells.size()) * res;
    // Compare in cells so that e.g. 4 cells of 0.05 m pass a 0.2 m minimum despite rounding.
    if (f.length_m + 1e-9 < options_.min_frontier_length_m) {
      ++result.dropped_short;
      continue;
    }
    double sx = 0.0, sy = 0.0;
    for (const GridCell& c : f.cells) {
      const WorldPoint p = cellCenter(map, c);
      sx += p.x;
      sy += p.y;
    }
    f.centroid = WorldPoint{sx / f.cells.size(), sy / f.cells.size()};
    f.centroid_distance_m = std::hypot(f.centroid.x - robot_x_m, f.centroid.y - robot_y_m);
    frontiers.push_back(std::move(f));
  }

  // Navigability, cached per cell: the predicate, or default_clearance_m of known free space.
  std::vector<int8_t> nav_cache(dist.size(), -1);
  const int clearance_cells = static_cast<int>(std::ceil(options_.default_clearance_m / res));
  const double clearance_sq =
      (options_.default_clearance_m / res) * (options_.default_clearance_m / res);
  auto isNavigable = [&](int col, int row) {
    int8_t& cached = nav_cache[index(col, row)];
    if (cached >= 0) return cached == 1;
    bool ok = true;
    if (navigable) {
      ok = navigable(col, row);
    } else {
      for (int dr = -clearance_cells; dr <= clearance_cells && ok; ++dr) {
        for (int dc = -clearance_cells; dc <= clearance_cells; ++dc) {
          if (dc * dc + dr * dr > clearance_sq + 1e-9) continue;
          const int nc = col + dc;
          const int nr = row + dr;
          if (!map.inBounds(nc, nr) || !isFree(nc, nr)) {
            ok = false;
            break;
          }
        }
      }
    }
    cached = ok ? 1 : 0;
    return ok;
  };

  // Target per frontier: the reachable navigable cell nearest the robot (BFS distance) within
  // target_radius_m of any of the frontier's cells.
  const int tr = static_cast<int>(std::ceil(options_.target_radius_m / res));
  const double tr_sq = (options_.target_radius_m / res) * (options_.target_radius_m / res);
  std::vector<int> stamp(dist.size(), -1);
  for (size_t fi = 0; fi < frontiers.size(); ++fi) {
    Frontier& f = frontiers[fi];
    int best = std::numeric_limits<int>::max();
    for (const GridCell& c : f.cells) {
      for (int dr = -tr; dr <= tr; ++dr) {
        for (int dc = -tr; dc <= tr; ++dc) {
          if (dc * dc + dr * dr > tr_sq + 1e-9) continue;
          const int nc = c.col + dc;
          const int nr = c.row + dr;
          if (!map.inBounds(nc, nr)) continue;
          const size_t ni = index(nc, nr);
          if (dist[ni] < 0 || dist[ni] >= best || stamp[ni] == static_cast<int>(fi)) continue;
          stamp[ni] = static_cast<int>(fi);
          if (!isNavigable(nc, nr)) continue;
          best = dist[ni];
          f.target_cell = GridCell{nc, nr};
        }
      }
    }
    if (best != std::numeric_limits<int>::max()) {
      f.has_target = true;
      f.target = cellCenter(map, f.target_cell);
      f.target_path_distance_m = best * res;
    }
  }

  std::stable_sort(frontiers.begin(), frontiers.end(), [](const Frontier& a, const Frontier& b) {
    return a.centroid_distance_m < b.centroid_distance_m;
  });
  result.frontiers = std::move(frontiers);
  return result;
}

}  // namespace mbot::navigation
