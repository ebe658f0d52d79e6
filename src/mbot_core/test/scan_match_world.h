// A synthetic building for the scan-matcher and pose-graph tests: a 20 x 20 m hall around a
// solid 10 x 10 m block, so a robot driving around the block closes a loop, with irregular
// boxes along the walls so no stretch of corridor looks like another. Scans are cast exactly
// on the grid (sim::World::castRay) with seeded range noise.
#pragma once

#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include "mbot_core/common/laser_rays.h"
#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/common/random.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/sim/world.h"
#include "mbot_core/slam/scan_matcher.h"

namespace mbot::test_worlds {

inline sim::World loopHall() {
  common::OccupancyMap m;
  const double res = 0.05;
  m.width = m.height = 400;  // 20 m
  m.resolution_m = res;
  m.cells.assign(static_cast<std::size_t>(m.width) * m.height, common::kFreeCell);
  auto box = [&](double x0, double y0, double x1, double y1) {
    for (int r = static_cast<int>(y0 / res); r < static_cast<int>(y1 / res); ++r) {
      for (int c = static_cast<int>(x0 / res); c < static_cast<int>(x1 / res); ++c) {
        if (c >= 0 && r >= 0 && c < m.width && r < m.height) {
          m.cells[static_cast<std::size_t>(r) * m.width + c] = common::kOccupiedCell;
        }
      }
    }
  };
  box(0, 0, 20, 0.2);  // outer walls
  box(0, 19.8, 20, 20);
  box(0, 0, 0.2, 20);
  box(19.8, 0, 20, 20);
  box(6, 6, 14, 14);  // the central block
  // Features: boxes of different sizes at irregular places, on both sides of each corridor.
  box(2.0, 0.2, 2.6, 0.9);
  box(4.5, 0.2, 4.8, 1.5);
  box(9.0, 0.2, 10.2, 0.6);
  box(13.3, 0.2, 13.6, 1.1);
  box(17.0, 0.2, 18.1, 1.4);
  box(19.1, 3.0, 19.8, 3.4);
  box(18.9, 7.5, 19.8, 8.7);
  box(19.4, 12.0, 19.8, 12.3);
  box(18.6, 16.0, 19.8, 16.6);
  box(15.0, 19.2, 15.6, 19.8);
  box(11.0, 18.7, 11.3, 19.8);
  box(6.5, 19.4, 8.0, 19.8);
  box(2.5, 18.9, 3.0, 19.8);
  box(0.2, 15.0, 1.0, 15.5);
  box(0.2, 10.5, 0.5, 11.8);
  box(0.2, 6.0, 1.3, 6.3);
  box(0.2, 2.8, 0.7, 3.5);
  box(14.0, 8.0, 14.5, 8.6);  // on the central block
  box(9.0, 14.0, 9.4, 14.7);
  box(5.4, 11.0, 6.0, 11.2);
  box(11.5, 5.5, 12.5, 6.0);
  return sim::World(m);
}

// A 360-ray scan from `pose` (laser at the body origin), range limit max_range_m, Gaussian
// range noise noise_m. Rays that hit nothing are no-return rays to max_range_m.
inline common::LaserRays castScan(const sim::World& world, const geometry::Pose2D& pose,
                                  double max_range_m, double noise_m, std::mt19937_64& rng,
                                  int num_rays = 360) {
  common::LaserRays rays;
  for (int i = 0; i < num_rays; ++i) {
    const double bearing = -M_PI + i * 2 * M_PI / num_rays;
    double r = world.castRay(pose.x, pose.y, pose.theta + bearing, max_range_m);
    common::LaserRay ray;
    ray.hit = r < max_range_m;
    if (ray.hit) r += noise_m * common::gaussian(rng);
    ray.end_x = static_cast<float>(r * std::cos(bearing));
    ray.end_y = static_cast<float>(r * std::sin(bearing));
    rays.rays.push_back(ray);
  }
  return rays;
}

// The hit points of a scan in its body frame, moved by `pose` (identity = body frame).
inline std::vector<slam::Point2> hitPoints(const common::LaserRays& rays,
                                           const geometry::Pose2D& pose = {}) {
  std::vector<slam::Point2> out;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  for (const common::LaserRay& r : rays.rays) {
    if (!r.hit) continue;
    out.push_back({pose.x + c * r.end_x - s * r.end_y, pose.y + s * r.end_x + c * r.end_y});
  }
  return out;
}

// Drives once around the central block of the synthetic hall (and 4 m on, past the start, so
// the loop closes with overlap), 0.1 m per scan. The "front end" reports the true motion with
// a heading bias per step and a small scale error: it drifts like a local SLAM without loop
// closure does.
struct LoopRun {
  std::vector<geometry::Pose2D> truth;
  std::vector<geometry::Pose2D> frontend;
  std::vector<common::LaserRays> scans;
};

inline LoopRun driveLoop(double heading_bias_per_step, uint64_t seed) {
  const sim::World world = loopHall();
  std::mt19937_64 rng(seed);
  LoopRun run;
  const geometry::Pose2D corners[5] = {{3, 3, 0}, {17, 3, 0}, {17, 17, 0}, {3, 17, 0}, {3, 3, 0}};
  std::vector<geometry::Pose2D> path;
  for (int side = 0; side < 4; ++side) {
    const geometry::Pose2D a = corners[side], b = corners[side + 1];
    const double heading = std::atan2(b.y - a.y, b.x - a.x);
    const int n = static_cast<int>(std::lround(std::hypot(b.x - a.x, b.y - a.y) / 0.1));
    for (int i = 0; i < n; ++i) {
      path.push_back({a.x + (b.x - a.x) * i / n, a.y + (b.y - a.y) * i / n, heading});
    }
  }
  for (int i = 0; i < 40; ++i) path.push_back({3.0 + 0.1 * i, 3.0, 0.0});
  geometry::Pose2D fe = path.front();
  for (size_t i = 0; i < path.size(); ++i) {
    if (i > 0) {
      geometry::Pose2D d = geometry::between(path[i - 1], path[i]);
      d.x *= 1.01;
      d.theta += heading_bias_per_step;
      fe = geometry::compose(fe, d);
    }
    run.truth.push_back(path[i]);
    run.frontend.push_back(fe);
    run.scans.push_back(castScan(world, path[i], 10.0, 0.01, rng));
  }
  return run;
}

}  // namespace mbot::test_worlds
