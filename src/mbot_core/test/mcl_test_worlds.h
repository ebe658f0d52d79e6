// Maps and simulated scans shared by the MCL tests (action/sensor model, particle filter).
#pragma once

#include <cmath>
#include <cstddef>
#include <random>

#include "mbot_core/common/laser_rays.h"
#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/common/random.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/sim/world.h"

namespace mbot::slam::mcl_test {

inline void fillRect(common::OccupancyMap* m, double x0, double y0, double x1, double y1) {
  for (int row = 0; row < m->height; ++row) {
    for (int col = 0; col < m->width; ++col) {
      const double x = m->origin_x_m + (col + 0.5) * m->resolution_m;
      const double y = m->origin_y_m + (row + 0.5) * m->resolution_m;
      if (x >= x0 && x <= x1 && y >= y0 && y <= y1) {
        m->cells[static_cast<size_t>(row) * m->width + col] = common::kOccupiedCell;
      }
    }
  }
}

// A rectangular room with interior_x_m x interior_y_m of free space inside a one-cell wall
// (origin at the outer corner, inner wall faces at res and res + interior) and boxes that break
// its symmetry: a corner block (bottom left), a bar, a block and a pillar.
inline common::OccupancyMap asymmetricRoom(double interior_x_m = 4.0, double interior_y_m = 3.5,
                                           double res = 0.05) {
  common::OccupancyMap m;
  m.width = static_cast<int>(std::lround(interior_x_m / res)) + 2;
  m.height = static_cast<int>(std::lround(interior_y_m / res)) + 2;
  m.resolution_m = res;
  m.cells.assign(static_cast<size_t>(m.width) * m.height, common::kFreeCell);
  const double ox = m.width * res;
  const double oy = m.height * res;
  fillRect(&m, 0.0, 0.0, ox, res);
  fillRect(&m, 0.0, oy - res, ox, oy);
  fillRect(&m, 0.0, 0.0, res, oy);
  fillRect(&m, ox - res, 0.0, ox, oy);
  fillRect(&m, 0.0, 0.0, 0.6, 0.5);  // corner block
  fillRect(&m, 1.0, 2.6, 1.8, 2.8);  // bar
  fillRect(&m, 2.9, 0.6, 3.3, 1.5);  // block
  fillRect(&m, 3.0, 3.0, 3.2, 3.2);  // pillar
  return m;
}

// The same map as a log-odds grid: occupied cells at +occ, free cells at free (all observed).
inline common::LogOddsGrid toLogOdds(const common::OccupancyMap& m, float occ = 3.5f,
                                     float free = -1.0f) {
  common::LogOddsGridOptions o;
  o.width_cells = m.width;
  o.height_cells = m.height;
  o.resolution_m = m.resolution_m;
  o.origin_x_m = m.origin_x_m;
  o.origin_y_m = m.origin_y_m;
  common::LogOddsGrid grid(o);
  for (int row = 0; row < m.height; ++row) {
    for (int col = 0; col < m.width; ++col) {
      grid.update(col, row, m.at(col, row) >= 50 ? occ : free);
    }
  }
  return grid;
}

// A 360-ray scan (one per degree, laser at the body origin) ray-cast at `pose`, with Gaussian
// range noise of range_noise_m; no wall within max_range_m is a no-return ray.
inline common::LaserRays simulateScan(const sim::World& world, const geometry::Pose2D& pose,
                                      std::mt19937_64* rng = nullptr, double range_noise_m = 0.0,
                                      int num_rays = 360, double max_range_m = 8.0) {
  common::LaserRays scan;
  for (int i = 0; i < num_rays; ++i) {
    const double a = -M_PI + 2.0 * M_PI * i / num_rays;
    double r = world.castRay(pose.x, pose.y, pose.theta + a, max_range_m);
    common::LaserRay ray;
    ray.hit = r < max_range_m;
    if (ray.hit && rng != nullptr) r += range_noise_m * common::gaussian(*rng);
    if (!ray.hit) r = max_range_m;
    ray.end_x = static_cast<float>(r * std::cos(a));
    ray.end_y = static_cast<float>(r * std::sin(a));
    scan.rays.push_back(ray);
  }
  return scan;
}

}  // namespace mbot::slam::mcl_test
