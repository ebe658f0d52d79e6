#include "mbot_core/slam/scan_preparation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mbot::slam {
namespace {

bool finitePose(const geometry::Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

// Range rules shared with slam::Mapper::integrateScan.
struct RangeRules {
  double min_r;        // below: skipped
  double clear_r;      // length of a ray that returned beyond max_range_m
  double no_return_r;  // length of a true no-return ray (+inf, >= range_max)
  double range_max;
  double max_range_m;

  // False when ray range r is skipped (or, *dropped set, a no-return with nothing to clear);
  // else *length and *hit.
  bool classify(double r, double* length, bool* hit, bool* dropped = nullptr) const {
    if (std::isnan(r) || r < min_r) return false;  // -inf lands here too
    const bool returned = r < range_max;           // false for +inf
    *hit = returned && r <= max_range_m;
    *length = *hit ? r : returned ? clear_r : no_return_r;
    if (*hit || *length > 0.0) return true;
    // A degenerate range_max <= 0, or no_return_clear_m = 0, leaves nothing to clear.
    if (dropped && !returned) *dropped = true;
    return false;
  }
};

}  // namespace

double latestRayTime(const LaserScan& scan) {
  if (scan.ranges.empty()) return scan.stamp_s;
  return scan.stamp_s + std::max(0.0, (scan.ranges.size() - 1) * scan.time_increment);
}

std::string ScanPreparationOptions::validate(const std::string& prefix) const {
  if (!std::isfinite(max_range_m) || max_range_m <= 0.0) {
    return prefix + "max_range_m must be finite and > 0";
  }
  if (!std::isfinite(min_range_m) || min_range_m < 0.0 || min_range_m >= max_range_m) {
    return prefix + "min_range_m must be in [0, max_range_m)";
  }
  if (std::isnan(no_return_clear_m) || no_return_clear_m < 0.0) {
    return prefix + "no_return_clear_m must be >= 0 (0 = no-return rays clear nothing)";
  }
  if (out_of_history != OutOfHistoryPolicy::kFallBackToNoDeskew &&
      out_of_history != OutOfHistoryPolicy::kSkipRays) {
    return prefix + "out_of_history must be kFallBackToNoDeskew or kSkipRays";
  }
  return "";
}

ScanPreparer::ScanPreparer(const ScanPreparationOptions& options) : options_(options) {
  const std::string error = options_.validate("ScanPreparationOptions.");
  if (!error.empty()) throw std::invalid_argument(error);
}

ScanPreparationStats ScanPreparer::prepare(const LaserScan& scan,
                                           const geometry::Pose2D& laser_in_body,
                                           double reference_time_s, const OdomHistory* odom,
                                           common::LaserRays* out) const {
  ScanPreparationStats stats;
  out->stamp_s = reference_time_s;
  out->rays.clear();
  out->rays_skipped = 0;
  const int n = static_cast<int>(scan.ranges.size());

  const bool scan_ok = std::isfinite(scan.angle_min) && std::isfinite(scan.angle_increment) &&
                       !std::isnan(scan.range_min) && !std::isnan(scan.range_max) &&
                       finitePose(laser_in_body) && std::isfinite(reference_time_s);
  if (!scan_ok) {
    out->rays_skipped = n;
    stats.deskew = DeskewStatus::kScanRejected;
    return stats;
  }
  // The options narrow the sensor's limits; an infinite range_max defers to max_range_m.
  const double clear_r = std::min(scan.range_max, options_.max_range_m);
  const RangeRules rules{std::max(scan.range_min, options_.min_range_m), clear_r,
                         std::min(clear_r, options_.no_return_clear_m), scan.range_max,
                         options_.max_range_m};
  const double ti = scan.time_increment;
  auto rayTime = [&](int k) { return scan.stamp_s + k * ti; };

  // Decide on de-skew before placing any ray, so a fallback scan is all-or-nothing.
  geometry::Pose2D ref_in_odom;
  bool deskew = false;
  bool skip_outside = false;
  if (!options_.deskew || odom == nullptr) {
    stats.deskew = DeskewStatus::kOff;
  } else if (ti == 0.0 || !std::isfinite(ti)) {
    stats.deskew = DeskewStatus::kNoRayTiming;
  } else {
    const bool ref_ok = odom->at(reference_time_s, &ref_in_odom);
    for (int k = 0; k < n; ++k) {
      double length = 0.0;
      bool hit = false;
      if (rules.classify(scan.ranges[k], &length, &hit) && (!ref_ok || !odom->covers(rayTime(k)))) {
        ++stats.rays_outside_history;
      }
    }
    if (stats.rays_outside_history == 0) {
      stats.deskew = DeskewStatus::kApplied;
      deskew = true;
    } else if (options_.out_of_history == OutOfHistoryPolicy::kSkipRays) {
      stats.deskew = ref_ok ? DeskewStatus::kApplied : DeskewStatus::kOutsideHistory;
      deskew = ref_ok;
      skip_outside = true;
    } else {
      stats.deskew = DeskewStatus::kOutsideHistory;
    }
  }
  const geometry::Pose2D odom_to_ref = geometry::inverse(ref_in_odom);

  out->rays.reserve(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    double length = 0.0;
    bool hit = false;
    bool dropped = false;
    if (!rules.classify(scan.ranges[k], &length, &hit, &dropped)) {
      ++(dropped ? stats.rays_no_return_dropped : out->rays_skipped);
      continue;
    }
    geometry::Pose2D laser = laser_in_body;
    if (deskew || skip_outside) {
      geometry::Pose2D body_in_odom;
      if (!deskew || !odom->at(rayTime(k), &body_in_odom)) {  // counted above
        ++out->rays_skipped;
        continue;
      }
      laser = geometry::compose(geometry::compose(odom_to_ref, body_in_odom), laser_in_body);
    }
    const double bearing = laser.theta + scan.angle_min + k * scan.angle_increment;
    common::LaserRay ray;
    ray.origin_x = static_cast<float>(laser.x);
    ray.origin_y = static_cast<float>(laser.y);
    ray.end_x = static_cast<float>(laser.x + length * std::cos(bearing));
    ray.end_y = static_cast<float>(laser.y + length * std::sin(bearing));
    ray.hit = hit;
    if (!std::isfinite(ray.origin_x) || !std::isfinite(ray.origin_y) || !std::isfinite(ray.end_x) ||
        !std::isfinite(ray.end_y)) {
      ++out->rays_skipped;  // e.g. a float overflow from an absurd pose
      continue;
    }
    out->rays.push_back(ray);
    ++(hit ? stats.rays_hit : stats.rays_no_return);
  }
  return stats;
}

ScanPreparationStats prepareScan(const LaserScan& scan, const geometry::Pose2D& laser_in_body,
                                 double reference_time_s, const OdomHistory* odom,
                                 const ScanPreparationOptions& options, common::LaserRays* out) {
  return ScanPreparer(options).prepare(scan, laser_in_body, reference_time_s, odom, out);
}

}  // namespace mbot::slam
