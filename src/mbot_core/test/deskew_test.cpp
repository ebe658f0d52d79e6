// De-skew evidence: a robot turning fast (and driving) in a known square room, scanned by the
// simulator's lidar with per-ray timing, mapped without and with de-skew and compared against
// the true walls.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/sim/lidar.h"
#include "mbot_core/sim/world.h"
#include "mbot_core/slam/mapper.h"
#include "mbot_core/slam/odom_history.h"
#include "mbot_core/slam/scan_preparation.h"
#include "sim_test_worlds.h"

namespace mbot::slam {
namespace {

using geometry::Pose2D;

constexpr double kRes = 0.05;
constexpr double kInterior = 6.0;  // room interior (m); walls one cell thick around it

// Constant body twist (v forward, w counter-clockwise) from `start` at t = 0: exact arcs.
struct Trajectory {
  Pose2D start;
  double v_mps;
  double w_radps;

  Pose2D at(double t) const {
    const double th = start.theta + w_radps * t;
    if (std::fabs(w_radps) < 1e-12) {
      return {start.x + v_mps * t * std::cos(th), start.y + v_mps * t * std::sin(th), th};
    }
    const double r = v_mps / w_radps;
    return {start.x + r * (std::sin(th) - std::sin(start.theta)),
            start.y - r * (std::cos(th) - std::cos(start.theta)), th};
  }
};

// Whether the cell holding (x, y), or one of its 8 neighbours, is a wall of the world.
bool nearWall(const sim::World& world, double x, double y) {
  int col = 0;
  int row = 0;
  world.worldToCell(x, y, &col, &row);
  for (int dr = -1; dr <= 1; ++dr) {
    for (int dc = -1; dc <= 1; ++dc) {
      if (world.cellSolid(col + dc, row + dr)) return true;
    }
  }
  return false;
}

struct Quality {
  double endpoints_near_wall = 0.0;  // fraction of hit end points within a cell of a wall
  double occupied_near_wall = 0.0;   // fraction of the map's occupied cells within a cell of one
  int occupied_cells = 0;
};

// Scans the room for `scans` revolutions while the robot follows `traj`, and maps every scan
// into a fresh grid with or without de-skew (reference time: the latest ray).
Quality mapWhileMoving(const Trajectory& traj, double lidar_rate_hz, int scans, bool deskew) {
  const sim::World world = sim::test_worlds::room(kInterior, kRes);
  sim::LidarParams lp;
  lp.rate_hz = lidar_rate_hz;
  lp.mount = {-0.03, 0.0, M_PI};  // backwards, as on the MBot
  sim::Lidar lidar(lp, 0.0);
  std::mt19937_64 rng(7);
  const double t_end = scans / lidar_rate_hz;
  auto pose_at = [&](double t) { return traj.at(t); };
  for (int i = 0; i * 0.001 < t_end + 0.01; ++i) {
    lidar.advance((i - 1) * 0.001, i * 0.001, pose_at, world, rng);
  }
  const std::vector<sim::Scan> sim_scans = lidar.takeScans();
  EXPECT_GE(static_cast<int>(sim_scans.size()), scans);

  // Odometry at 100 Hz in an odom frame offset from the map (only relative motion is used).
  const Pose2D map_to_odom{1.0, -2.0, 0.7};
  OdomHistory odom;
  for (int i = -10; i * 0.01 <= t_end + 0.1; ++i) {
    odom.push(i * 0.01, geometry::between(map_to_odom, traj.at(i * 0.01)));
  }

  common::LogOddsGridOptions go;
  go.width_cells = go.height_cells = static_cast<int>(std::lround(kInterior / kRes)) + 2;
  go.resolution_m = kRes;
  go.origin_x_m = go.origin_y_m = 0.0;  // aligned with the world's cells
  common::LogOddsGrid grid(go);
  slam::MapperOptions mo;
  mo.max_range_m = 12.0;
  slam::Mapper mapper(mo);
  ScanPreparationOptions po;
  po.max_range_m = 12.0;
  po.deskew = deskew;
  const ScanPreparer prep(po);

  int hits = 0;
  int hits_near = 0;
  common::LaserRays rays;
  for (int k = 0; k < scans; ++k) {
    const sim::Scan& s = sim_scans[k];
    const LaserScan scan{s.stamp_s,   s.angle_min, s.angle_increment, s.time_increment,
                         s.range_min, s.range_max, s.ranges};
    const double t_ref = latestRayTime(scan);
    const ScanPreparationStats st = prep.prepare(scan, lp.mount, t_ref, &odom, &rays);
    EXPECT_EQ(st.deskewApplied(), deskew);
    const Pose2D body = traj.at(t_ref);
    mapper.integrateRays(body, rays, &grid);
    for (const common::LaserRay& r : rays.rays) {
      if (!r.hit) continue;
      const Pose2D end = geometry::compose(body, {r.end_x, r.end_y, 0.0});
      ++hits;
      if (nearWall(world, end.x, end.y)) ++hits_near;
    }
  }
  Quality q;
  q.endpoints_near_wall = static_cast<double>(hits_near) / hits;
  int near = 0;
  for (int row = 0; row < grid.height(); ++row) {
    for (int col = 0; col < grid.width(); ++col) {
      if (grid.at(col, row) <= 0.0f) continue;
      ++q.occupied_cells;
      double x = 0.0;
      double y = 0.0;
      grid.cellToWorld(col, row, &x, &y);
      if (nearWall(world, x, y)) ++near;
    }
  }
  q.occupied_near_wall = static_cast<double>(near) / q.occupied_cells;
  return q;
}

void compare(const char* name, const Trajectory& traj, double lidar_rate_hz, int scans,
             double min_with, double max_without) {
  const Quality without = mapWhileMoving(traj, lidar_rate_hz, scans, false);
  const Quality with = mapWhileMoving(traj, lidar_rate_hz, scans, true);
  std::printf(
      "[ deskew ] %s (v %.2f m/s, w %.2f rad/s, scan %.3f s, %d scans): hit end points within "
      "one cell of a wall: %.1f%% without, %.1f%% with de-skew; occupied cells near a wall: "
      "%.1f%% of %d without, %.1f%% of %d with\n",
      name, traj.v_mps, traj.w_radps, 1.0 / lidar_rate_hz, scans,
      100.0 * without.endpoints_near_wall, 100.0 * with.endpoints_near_wall,
      100.0 * without.occupied_near_wall, without.occupied_cells, 100.0 * with.occupied_near_wall,
      with.occupied_cells);
  EXPECT_GE(with.endpoints_near_wall, min_with);
  EXPECT_GE(with.occupied_near_wall, min_with);
  EXPECT_LE(without.endpoints_near_wall, max_without);
  EXPECT_LE(without.occupied_near_wall, max_without);
}

TEST(SlamDeskew, FastTurnAndDriveMapsTheTrueWallsOnlyWithDeskew) {
  compare("turn 3 rad/s + drive", {{2.8, 3.0, 0.3}, 0.5, 3.0}, 5.0, 3, 0.95, 0.6);
}

TEST(SlamDeskew, TurnInPlaceAtTheMBotsRate) {
  compare("turn in place 2 rad/s", {{3.05, 3.05, 0.0}, 0.0, 2.0}, 8.0, 4, 0.95, 0.7);
}

TEST(SlamDeskew, DrivingStraightFast) {
  compare("drive 0.5 m/s", {{1.0, 2.0, 0.4}, 0.5, 0.0}, 5.0, 3, 0.95, 0.9);
}

}  // namespace
}  // namespace mbot::slam
