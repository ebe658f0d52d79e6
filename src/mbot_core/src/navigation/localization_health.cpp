#include "mbot_core/navigation/localization_health.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "mbot_core/geometry/angles.h"
#include "mbot_core/geometry/pose_input.h"

namespace mbot::navigation {

std::string LocalizationHealthOptions::validate(const std::string& prefix) const {
  std::ostringstream out;
  auto positive = [&](const char* name, double v) {
    if (!(std::isfinite(v) && v > 0.0)) out << prefix << name << ": must be > 0, got " << v << "\n";
  };
  auto non_negative = [&](const char* name, double v) {
    if (!(std::isfinite(v) && v >= 0.0)) {
      out << prefix << name << ": must be >= 0, got " << v << "\n";
    }
  };
  positive("max_speed_m_s", max_speed_m_s);
  positive("max_angular_speed_rad_s", max_angular_speed_rad_s);
  positive("jump_margin_m", jump_margin_m);
  positive("jump_margin_rad", jump_margin_rad);
  positive("max_std_xy_m", max_std_xy_m);
  positive("max_std_yaw_rad", max_std_yaw_rad);
  non_negative("map_margin_m", map_margin_m);
  non_negative("recovery_hold_s", recovery_hold_s);
  if (std::isfinite(max_std_yaw_rad) && max_std_yaw_rad > M_PI) {
    out << prefix << "max_std_yaw_rad: must be <= pi (a wrapped yaw spread never exceeds it), got "
        << max_std_yaw_rad << "\n";
  }
  return out.str();
}

namespace {
LocalizationHealthOptions validated(const LocalizationHealthOptions& o) {
  const std::string error = o.validate();
  if (!error.empty()) throw std::invalid_argument(error);
  return o;
}
}  // namespace

LocalizationHealth::LocalizationHealth(const LocalizationHealthOptions& options)
    : options_(validated(options)) {}

void LocalizationHealth::setMap(const common::OccupancyMap& map) {
  common::OccupancyMap geometry;
  geometry.width = map.width;
  geometry.height = map.height;
  geometry.resolution_m = map.resolution_m;
  geometry.origin_x_m = map.origin_x_m;
  geometry.origin_y_m = map.origin_y_m;
  geometry.origin_yaw_rad = map.origin_yaw_rad;
  bounds_ = geometry;
}

void LocalizationHealth::setCovariance(const double* covariance, std::size_t size) {
  geometry::CovarianceOptions o;
  o.max_std_xy_m = options_.max_std_xy_m;
  o.max_std_yaw_rad = options_.max_std_yaw_rad;
  const geometry::PlanarCovarianceResult r = geometry::checkPlanarCovariance(covariance, size, o);
  covariance_error_ = r.ok ? "" : "SLAM particle spread: " + r.reason;
}

void LocalizationHealth::reset() {
  last_pose_.reset();
  lost_ = false;
  reason_.clear();
  lost_because_.clear();
  healthy_since_s_.reset();
}

std::string LocalizationHealth::check(const geometry::Pose2D& pose, double stamp_s) {
  std::ostringstream why;
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta) ||
      !std::isfinite(stamp_s)) {
    why << "pose (" << pose.x << ", " << pose.y << ", " << pose.theta << ") at " << stamp_s
        << " s is not finite";
    last_pose_.reset();  // never a reference for the next jump check
    return why.str();
  }
  const std::optional<geometry::Pose2D> previous = last_pose_;
  const double previous_stamp = last_stamp_s_;
  last_pose_ = pose;
  last_stamp_s_ = stamp_s;
  if (previous) {
    const double dt = stamp_s - previous_stamp;
    if (dt < 0.0) {
      why << "pose stamp went back in time by " << -dt << " s";
      return why.str();
    }
    const double d = std::hypot(pose.x - previous->x, pose.y - previous->y);
    const double dyaw = std::fabs(geometry::angleDiff(pose.theta, previous->theta));
    const double excess_m = d - options_.max_speed_m_s * dt;
    const double excess_rad = dyaw - options_.max_angular_speed_rad_s * dt;
    max_jump_excess_m_ = std::max(max_jump_excess_m_, excess_m);
    max_jump_excess_rad_ = std::max(max_jump_excess_rad_, excess_rad);
    if (excess_m > options_.jump_margin_m) {
      why.precision(3);
      why << "pose jumped " << d << " m in " << dt << " s (from (" << previous->x << ", "
          << previous->y << ") to (" << pose.x << ", " << pose.y << "); max_speed_m_s "
          << options_.max_speed_m_s << " + jump_margin_m " << options_.jump_margin_m << ")";
      return why.str();
    }
    if (excess_rad > options_.jump_margin_rad) {
      why.precision(3);
      why << "heading jumped " << dyaw << " rad in " << dt << " s (max_angular_speed_rad_s "
          << options_.max_angular_speed_rad_s << " + jump_margin_rad " << options_.jump_margin_rad
          << ")";
      return why.str();
    }
  }
  if (!covariance_error_.empty()) return covariance_error_;
  if (bounds_) {
    const geometry::MapBoundsResult r =
        geometry::checkInsideMap(pose.x, pose.y, *bounds_, options_.map_margin_m);
    if (!r.ok) return "pose off the map: " + r.reason;
  }
  return "";
}

HealthVerdict LocalizationHealth::updatePose(const geometry::Pose2D& pose, double stamp_s) {
  HealthVerdict v;
  const std::string problem = check(pose, stamp_s);
  if (!problem.empty()) {
    v.became_lost = !lost_;
    lost_ = true;
    lost_because_ = problem;
    reason_ = problem;
    healthy_since_s_.reset();
  } else if (lost_) {
    if (!healthy_since_s_) healthy_since_s_ = stamp_s;
    const double held = stamp_s - *healthy_since_s_;
    if (held >= options_.recovery_hold_s) {
      lost_ = false;
      reason_.clear();
      healthy_since_s_.reset();
      v.recovered = true;
    } else {
      std::ostringstream why;
      why.precision(3);
      why << "recovering: healthy for " << held << " of recovery_hold_s "
          << options_.recovery_hold_s << " s (lost: " << lost_because_ << ")";
      reason_ = why.str();
    }
  }
  v.healthy = !lost_;
  v.reason = reason_;
  return v;
}

}  // namespace mbot::navigation
