#include "mbot_core/geometry/pose_input.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace mbot::geometry {

namespace {

// Shortest round-trip formatting for values in reasons (1e+300, nan, 0.1).
std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

PlanarPoseResult checkPlanarPose(const PoseInput& p, const PlanarPoseOptions& options) {
  PlanarPoseResult r;
  const struct {
    const char* name;
    double value;
  } fields[] = {{"position.x", p.x},     {"position.y", p.y},     {"position.z", p.z},
                {"orientation.x", p.qx}, {"orientation.y", p.qy}, {"orientation.z", p.qz},
                {"orientation.w", p.qw}};
  for (const auto& f : fields) {
    if (!std::isfinite(f.value)) {
      r.reason = std::string(f.name) + " = " + num(f.value) + " is not finite";
      return r;
    }
  }
  // Finite components can still overflow the squared norm (1e200^2): hypot-style scaling.
  const double scale =
      std::max({std::fabs(p.qx), std::fabs(p.qy), std::fabs(p.qz), std::fabs(p.qw)});
  double norm = 0.0;
  if (scale > 0.0) {
    const double a = p.qx / scale, b = p.qy / scale, c = p.qz / scale, d = p.qw / scale;
    norm = scale * std::sqrt(a * a + b * b + c * c + d * d);
  }
  if (!(norm > options.min_quaternion_norm)) {
    r.reason = "zero-length quaternion (norm " + num(norm) + ", must be > " +
               num(options.min_quaternion_norm) + ")";
    return r;
  }
  // Normalise via the scaled components (no overflow for huge finite values).
  const double x = p.qx / norm, y = p.qy / norm, z = p.qz / norm, w = p.qw / norm;
  // Body z axis in the world: (2(xz + wy), 2(yz - wx), 1 - 2(x^2 + y^2)); the tilt is its angle to
  // the world z axis (atan2 keeps precision for small angles, where acos would not).
  const double zx = 2.0 * (x * z + w * y);
  const double zy = 2.0 * (y * z - w * x);
  const double zz = 1.0 - 2.0 * (x * x + y * y);
  const double tilt = std::atan2(std::hypot(zx, zy), zz);
  if (tilt > options.max_tilt_rad) {
    const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
    const double pitch = std::asin(std::clamp(2.0 * (w * y - z * x), -1.0, 1.0));
    r.reason = "orientation tilted " + num(tilt) + " rad out of the plane (roll " + num(roll) +
               ", pitch " + num(pitch) + "; max_tilt_rad " + num(options.max_tilt_rad) + ")";
    return r;
  }
  r.ok = true;
  r.x_m = p.x;
  r.y_m = p.y;
  r.yaw_rad = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  if (r.yaw_rad <= -M_PI) r.yaw_rad = M_PI;
  return r;
}

PlanarCovarianceResult checkPlanarCovariance(const double* covariance, std::size_t size,
                                             const CovarianceOptions& options) {
  PlanarCovarianceResult r;
  if (covariance == nullptr || size != 36) {
    r.reason = "covariance has " + std::to_string(covariance == nullptr ? 0 : size) +
               " entries, expected 36 (6x6 row-major)";
    return r;
  }
  const struct {
    std::size_t index;
    const char* what;
    double max_std;
    const char* max_name;
    const char* unit;
  } entries[] = {{0, "x variance", options.max_std_xy_m, "max_std_xy_m", "m"},
                 {7, "y variance", options.max_std_xy_m, "max_std_xy_m", "m"},
                 {35, "yaw variance", options.max_std_yaw_rad, "max_std_yaw_rad", "rad"}};
  for (const auto& e : entries) {
    const double v = covariance[e.index];
    const std::string field =
        "covariance[" + std::to_string(e.index) + "] (" + e.what + ") = " + num(v);
    if (!std::isfinite(v)) {
      r.reason = field + " is not finite";
      return r;
    }
    if (v < 0.0) {
      r.reason = field + " is negative";
      return r;
    }
    const double std_dev = std::sqrt(v);
    if (std_dev > e.max_std) {
      r.reason = field + ": std " + num(std_dev) + " " + e.unit + " exceeds " + e.max_name + " " +
                 num(e.max_std);
      return r;
    }
  }
  r.ok = true;
  r.var_x_m2 = covariance[0];
  r.var_y_m2 = covariance[7];
  r.var_yaw_rad2 = covariance[35];
  return r;
}

MapBoundsResult checkInsideMap(double x_m, double y_m, const common::OccupancyMap& map,
                               double margin_m) {
  MapBoundsResult r;
  if (!std::isfinite(x_m) || !std::isfinite(y_m)) {
    r.reason = "position (" + num(x_m) + ", " + num(y_m) + ") is not finite";
    return r;
  }
  if (map.width <= 0 || map.height <= 0) {
    r.reason = "the map is empty";
    return r;
  }
  // Into the map's own axes (its origin may be rotated).
  const double dx = x_m - map.origin_x_m;
  const double dy = y_m - map.origin_y_m;
  const double c = std::cos(map.origin_yaw_rad);
  const double s = std::sin(map.origin_yaw_rad);
  const double u = c * dx + s * dy;
  const double v = -s * dx + c * dy;
  const double w = map.width * map.resolution_m;
  const double h = map.height * map.resolution_m;
  const double m = std::max(0.0, margin_m);
  if (u < -m || v < -m || u > w + m || v > h + m) {
    r.reason = "position (" + num(x_m) + ", " + num(y_m) + ") is outside the map (" + num(w) +
               " x " + num(h) + " m from (" + num(map.origin_x_m) + ", " + num(map.origin_y_m) +
               ")) plus a margin of " + num(m) + " m";
    return r;
  }
  r.ok = true;
  return r;
}

}  // namespace mbot::geometry
