#include "mbot_core/slam/mapper.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mbot_core/common/bresenham.h"

namespace mbot::slam {

std::string MapperOptions::validate(const std::string& prefix) const {
  if (!std::isfinite(l_occ) || l_occ <= 0.0f) return prefix + "l_occ must be finite and > 0";
  if (!std::isfinite(l_free) || l_free >= 0.0f) return prefix + "l_free must be finite and < 0";
  if (!std::isfinite(max_range_m) || max_range_m <= 0.0) {
    return prefix + "max_range_m must be finite and > 0";
  }
  if (!std::isfinite(min_range_m) || min_range_m < 0.0 || min_range_m >= max_range_m) {
    return prefix + "min_range_m must be in [0, max_range_m)";
  }
  if (std::isnan(no_return_clear_m) || no_return_clear_m < 0.0) {
    return prefix + "no_return_clear_m must be >= 0 (0 = no-return rays clear nothing)";
  }
  if (!std::isfinite(protect_log_odds) || protect_log_odds < 0.0f) {
    return prefix + "protect_log_odds must be finite and >= 0 (0 = off)";
  }
  if (!std::isfinite(l_occ_range_m) || l_occ_range_m < 0.0) {
    return prefix + "l_occ_range_m must be finite and >= 0 (0 = off)";
  }
  return "";
}

Mapper::Mapper(const MapperOptions& options) : options_(options) {
  const std::string error = options_.validate("MapperOptions.");
  if (!error.empty()) throw std::invalid_argument(error);
}

ScanIntegrationStats Mapper::integrateScan(const geometry::Pose2D& laser_pose_in_map,
                                           const std::vector<float>& ranges, double angle_min,
                                           double angle_increment, double range_min,
                                           double range_max, common::LogOddsGrid* grid) {
  ScanIntegrationStats stats;
  const bool scan_ok =
      grid != nullptr && std::isfinite(laser_pose_in_map.x) && std::isfinite(laser_pose_in_map.y) &&
      std::isfinite(laser_pose_in_map.theta) && std::isfinite(angle_min) &&
      std::isfinite(angle_increment) && !std::isnan(range_min) && !std::isnan(range_max);
  if (!scan_ok) {
    stats.rays_skipped = static_cast<int>(ranges.size());
    return stats;
  }

  // The options narrow the sensor's limits; an infinite range_max defers to max_range_m.
  const double min_r = std::max(range_min, options_.min_range_m);
  const double clear_r = std::min(range_max, options_.max_range_m);
  const double no_return_r = std::min(clear_r, options_.no_return_clear_m);

  int laser_col = 0;
  int laser_row = 0;
  grid->worldToCell(laser_pose_in_map.x, laser_pose_in_map.y, &laser_col, &laser_row);

  for (size_t i = 0; i < ranges.size(); ++i) {
    const double r = ranges[i];
    if (std::isnan(r) || r < min_r) {  // -inf lands here too: "closer than range_min"
      ++stats.rays_skipped;
      continue;
    }
    const bool returned = r < range_max;  // false for +inf
    const bool hit = returned && r <= options_.max_range_m;
    const double length = hit ? r : returned ? clear_r : no_return_r;
    if (!hit && !(length > 0.0)) {  // degenerate range_max <= 0: nothing to clear
      ++stats.rays_skipped;
      continue;
    }
    const double bearing = laser_pose_in_map.theta + angle_min + i * angle_increment;
    int end_col = 0;
    int end_row = 0;
    grid->worldToCell(laser_pose_in_map.x + length * std::cos(bearing),
                      laser_pose_in_map.y + length * std::sin(bearing), &end_col, &end_row);

    traceRay(laser_col, laser_row, end_col, end_row, hit, hitLogOdds(r), grid);
    if (hit) ++stats.rays_hit;
    ++stats.rays_used;
  }
  return stats;
}

ScanIntegrationStats Mapper::integrateRays(const geometry::Pose2D& body_pose_in_map,
                                           const common::LaserRays& rays,
                                           common::LogOddsGrid* grid) {
  ScanIntegrationStats stats;
  const bool pose_ok = std::isfinite(body_pose_in_map.x) && std::isfinite(body_pose_in_map.y) &&
                       std::isfinite(body_pose_in_map.theta);
  if (grid == nullptr || !pose_ok) {
    stats.rays_skipped = static_cast<int>(rays.rays.size()) + rays.rays_skipped;
    return stats;
  }
  stats.rays_skipped = rays.rays_skipped;
  const double c = std::cos(body_pose_in_map.theta);
  const double s = std::sin(body_pose_in_map.theta);
  const double px = body_pose_in_map.x;
  const double py = body_pose_in_map.y;
  for (const common::LaserRay& ray : rays.rays) {
    double ox = 0.0, oy = 0.0, ex = 0.0, ey = 0.0, range = 0.0;
    bool hit = false;
    if (!raySegment(c, s, px, py, ray, &ox, &oy, &ex, &ey, &hit, &range)) {
      ++stats.rays_skipped;
      continue;
    }
    int origin_col = 0;
    int origin_row = 0;
    int end_col = 0;
    int end_row = 0;
    grid->worldToCell(ox, oy, &origin_col, &origin_row);
    grid->worldToCell(ex, ey, &end_col, &end_row);
    traceRay(origin_col, origin_row, end_col, end_row, hit, hitLogOdds(range), grid);
    if (hit) ++stats.rays_hit;
    ++stats.rays_used;
  }
  return stats;
}

bool Mapper::raySegment(double c, double s, double px, double py, const common::LaserRay& ray,
                        double* ox, double* oy, double* ex, double* ey, bool* hit,
                        double* range) const {
  if (!std::isfinite(ray.origin_x) || !std::isfinite(ray.origin_y) || !std::isfinite(ray.end_x) ||
      !std::isfinite(ray.end_y)) {
    return false;
  }
  double dx = static_cast<double>(ray.end_x) - ray.origin_x;
  double dy = static_cast<double>(ray.end_y) - ray.origin_y;
  const double length = std::hypot(dx, dy);
  if (length < options_.min_range_m - kRangeSlackM) return false;
  *range = length;
  *hit = ray.hit;
  if (length > options_.max_range_m + kRangeSlackM) {  // as integrateScan: beyond = no return
    dx *= options_.max_range_m / length;
    dy *= options_.max_range_m / length;
    *hit = false;
  }
  *ox = px + c * ray.origin_x - s * ray.origin_y;
  *oy = py + s * ray.origin_x + c * ray.origin_y;
  *ex = *ox + c * dx - s * dy;
  *ey = *oy + s * dx + c * dy;
  return true;
}

common::CellBox Mapper::rayCells(const geometry::Pose2D& body_pose_in_map,
                                 const common::LaserRays& rays,
                                 const common::LogOddsGrid& grid) const {
  common::CellBox box;
  if (!std::isfinite(body_pose_in_map.x) || !std::isfinite(body_pose_in_map.y) ||
      !std::isfinite(body_pose_in_map.theta)) {
    return box;
  }
  const double c = std::cos(body_pose_in_map.theta);
  const double s = std::sin(body_pose_in_map.theta);
  for (const common::LaserRay& ray : rays.rays) {
    double ox = 0.0, oy = 0.0, ex = 0.0, ey = 0.0, range = 0.0;
    bool hit = false;
    if (!raySegment(c, s, body_pose_in_map.x, body_pose_in_map.y, ray, &ox, &oy, &ex, &ey, &hit,
                    &range)) {
      continue;
    }
    int col = 0, row = 0;
    grid.worldToCell(ox, oy, &col, &row);
    box.add(col, row);
    grid.worldToCell(ex, ey, &col, &row);
    box.add(col, row);
  }
  return box;
}

float Mapper::hitLogOdds(double range_m) const {
  if (options_.l_occ_range_m > 0.0 && range_m > options_.l_occ_range_m) {
    return static_cast<float>(options_.l_occ * (options_.l_occ_range_m / range_m));
  }
  return options_.l_occ;
}

void Mapper::traceRay(int origin_col, int origin_row, int end_col, int end_row, bool hit,
                      float l_hit, common::LogOddsGrid* grid) {
  common::bresenhamLine(origin_col, origin_row, end_col, end_row, &ray_cells_);
  // update() ignores out-of-grid cells, which clips the ray. The line is at most
  // max_range_m / resolution cells long, so walking its off-grid part is cheap.
  const size_t n_free = hit ? ray_cells_.size() - 1 : ray_cells_.size();
  const float occupied = grid->options().occupied_threshold;
  const bool protect = options_.protect_log_odds > 0.0f;
  for (size_t k = 0; k < n_free; ++k) {
    const int col = ray_cells_[k].first;
    const int row = ray_cells_[k].second;
    const float l = grid->at(col, row);
    if (!hit && k > 0 && grid->observed(col, row) && l > occupied) break;
    if (protect && l >= options_.protect_log_odds) continue;
    grid->update(col, row, options_.l_free);
  }
  if (hit) grid->update(end_col, end_row, l_hit);
}

}  // namespace mbot::slam
