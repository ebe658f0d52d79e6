// Inverse sensor model: integrates one laser scan into a LogOddsGrid (seed report II-B-1).
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "mbot_core/common/laser_rays.h"
#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/geometry/pose2d.h"

namespace mbot::slam {

struct MapperOptions {
  float l_occ = 3.5f;    // log odds added to the cell a hit ray ends in; > 0
  float l_free = -1.0f;  // log odds added to every cell a ray passes through; < 0
  // Rays are used out to min(max_range_m, scan range_max); a return beyond it is treated as
  // "no return" (free space up to max_range_m, nothing occupied).
  double max_range_m = 5.0;
  // Returns below max(min_range_m, scan range_min) are dropped (robot body, lidar self-hits).
  double min_range_m = 0.0;
  // integrateScan: a true no-return (+inf or >= range_max) clears free space only out to
  // min(no_return_clear_m, max_range_m, range_max); 0 = it is skipped. A return beyond
  // max_range_m (below range_max) still clears out to max_range_m. Default +inf: out to
  // max_range_m (the behaviour before the option). Prepared rays (integrateRays) carry the
  // ScanPreparationOptions field of the same name instead. >= 0.
  double no_return_clear_m = std::numeric_limits<double>::infinity();
  // Free-space updates skip cells whose log odds are >= this (confirmed walls): rays that graze
  // a one-cell wall, or cross it through a corner, cannot erode it. 0 = off; else it must be
  // above the grid's occupied threshold. (A protected cell is never cleared again: fine for
  // static worlds, keep it off where obstacles move.)
  float protect_log_odds = 0.0f;
  // A hit farther than this adds l_occ * l_occ_range_m / range instead of l_occ: the end point
  // of a long ray is less sure (a heading error of e rad puts it range * e off; 0.005 rad is 5 cm,
  // a cell, at 10 m), so a far hit alone cannot lift a cell past protect_log_odds before nearer
  // rays clear it. 0 = every hit adds l_occ (the seed's model). >= 0.
  double l_occ_range_m = 0.0;

  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

struct ScanIntegrationStats {
  int rays_used = 0;     // hits plus no-return rays that cleared free space
  int rays_hit = 0;      // of rays_used, those that marked an end cell with l_occ
  int rays_skipped = 0;  // NaN, below the minimum range, or the whole scan rejected
};

class Mapper {
 public:
  static constexpr double kRangeSlackM = 1e-4;

  // `options` must be valid; throws std::invalid_argument with validate()'s message otherwise.
  explicit Mapper(const MapperOptions& options);

  const MapperOptions& options() const { return options_; }

  // Integrates one scan. laser_pose_in_map is the laser frame in the grid's (map) frame at the
  // time of the scan (m, rad; no de-skew: all rays share it). Ray i has bearing
  // angle_min + i * angle_increment in the laser frame and range ranges[i] (m), following
  // sensor_msgs/LaserScan: +inf or >= range_max means no return, NaN means invalid.
  //  - hit (finite, >= min range, < range_max and <= max_range_m): the Bresenham cells from the
  //    laser's cell to the end cell get l_free, the end cell gets l_occ instead;
  //  - no return (+inf, >= range_max, or > max_range_m): the cells up to the point at
  //    min(max_range_m, range_max), that end cell included, get l_free; nothing is occupied.
  //    The ray stops before the first occupied cell (log odds > the grid's threshold) after the
  //    laser's own: an invalid sample (RPLidar dropouts come as +inf) must not see through or
  //    erase a known wall;
  //  - NaN, -inf or below max(range_min, min_range_m): skipped.
  // Cells outside the grid are ignored (rays are clipped, the laser may be off the map). A
  // non-finite pose or angle, or a null grid, rejects the whole scan (all rays skipped).
  ScanIntegrationStats integrateScan(const geometry::Pose2D& laser_pose_in_map,
                                     const std::vector<float>& ranges, double angle_min,
                                     double angle_increment, double range_min, double range_max,
                                     common::LogOddsGrid* grid);

  // Integrates a prepared scan (slam::ScanPreparer, whose options carry the same min/max range
  // rules; give both the same values). Every ray is transformed from the body frame at
  // rays.stamp_s to the map by body_pose_in_map (base_link in the grid's frame at that time)
  // and traced with the same rules as integrateScan: the Bresenham cells from the origin's cell
  // to the end's cell get l_free, except that a hit's end cell gets l_occ instead; a non-hit
  // ray clears its end cell too. Cells outside the grid are ignored. The segment lengths are
  // re-checked against this mapper's limits (with kRangeSlackM for the float storage): a ray
  // longer than max_range_m is shortened to it and becomes a no-return ray, one shorter than
  // min_range_m is skipped; this also bounds the work per ray. rays_skipped =
  // rays.rays_skipped plus skipped rays (too short, non-finite coordinates); a non-finite pose
  // or a null grid rejects the whole scan (every ray, and rays.rays_skipped, counted).
  ScanIntegrationStats integrateRays(const geometry::Pose2D& body_pose_in_map,
                                     const common::LaserRays& rays, common::LogOddsGrid* grid);

  // The box of every cell of `grid` (in or out of it) that integrateRays would trace for the
  // same pose and rays: a grid grown to contain it maps the whole scan. Empty for a non-finite
  // pose or no usable ray.
  common::CellBox rayCells(const geometry::Pose2D& body_pose_in_map, const common::LaserRays& rays,
                           const common::LogOddsGrid& grid) const;

 private:
  // The map-frame segment of one prepared ray under integrateRays' rules and *range, the ray's
  // length as measured (before shortening to max_range_m); false when skipped.
  bool raySegment(double c, double s, double px, double py, const common::LaserRay& ray, double* ox,
                  double* oy, double* ex, double* ey, bool* hit, double* range) const;

  // The shared inverse sensor model for one ray between two cells (see integrateScan).
  // A hit's end cell gets hitLogOdds(range).
  void traceRay(int origin_col, int origin_row, int end_col, int end_row, bool hit, float l_hit,
                common::LogOddsGrid* grid);
  // l_occ, scaled down beyond l_occ_range_m.
  float hitLogOdds(double range_m) const;

  const MapperOptions options_;
  std::vector<std::pair<int, int>> ray_cells_;  // reused across rays and scans
};

}  // namespace mbot::slam
