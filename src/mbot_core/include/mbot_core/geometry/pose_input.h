// Validation of planar poses that arrive from outside (rviz goals, /initialpose, service
// requests, tf): one bad message must never become a pose the robot acts on.
//
// Three independent checks, each returning a value (never throwing):
//   checkPlanarPose()       position + quaternion -> x, y, yaw (finite, normalisable, level)
//   checkPlanarCovariance() 6x6 row-major pose covariance -> x, y, yaw variances (bounded)
//   checkInsideMap()        a point inside a map's rectangle plus a margin
// Each failure carries a one-line reason naming the field and its value, e.g.
//   "orientation.w = nan is not finite", "zero-length quaternion (norm 0)",
//   "covariance[0] (x variance) = 1e+300: std 1e+150 m exceeds max_std_xy_m 20".
//
// Frames and units: metres, radians, yaw CCW positive about +z (REP 103). The quaternion is
// (x, y, z, w) as in geometry_msgs/Quaternion.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>

#include "mbot_core/common/occupancy_map.h"

namespace mbot::geometry {

// A pose as it comes in a geometry_msgs/Pose (position z is checked for finiteness only).
struct PoseInput {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double qx = 0.0;
  double qy = 0.0;
  double qz = 0.0;
  double qw = 1.0;
};

struct PlanarPoseOptions {
  // Quaternions with a norm at or below this are refused as "zero-length quaternion" (they carry
  // no orientation; normalising them would amplify noise into an arbitrary yaw).
  double min_quaternion_norm = 1e-6;
  // Tilt = angle between the body z axis and the world z axis (covers roll and pitch together).
  // Above this the pose is refused: the robot drives in the plane. 0.1 rad = 5.7 degrees.
  double max_tilt_rad = 0.1;
};

struct PlanarPoseResult {
  bool ok = false;
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;  // in (-pi, pi], from the normalised quaternion
  std::string reason;    // empty when ok
};

// Checks, in this order (the first failure is reported):
//   1. every position and quaternion component finite     "position.x = inf is not finite"
//   2. quaternion norm > min_quaternion_norm              "zero-length quaternion (norm 0)"
//   3. after normalising, tilt <= max_tilt_rad (boundary accepted)
//                                                          "orientation tilted 0.52 rad out of the
//                                                           plane (roll 0.5, pitch 0.1;
//                                                           max_tilt_rad 0.1)"
// A non-unit but normalisable quaternion (e.g. w = 2) is accepted and normalised before use.
PlanarPoseResult checkPlanarPose(const PoseInput& pose, const PlanarPoseOptions& options = {});

struct CovarianceOptions {
  // Standard deviations above these are REFUSED, not clamped: a sender that is less sure of the
  // pose than the size of the map has not given a pose at all, and clamping would accept any
  // garbage (1e300) as a "very uncertain" estimate. The caller keeps its previous estimate (or
  // asks for global localisation). Boundaries are accepted. Defaults: 20 m (larger than any
  // MBot arena), pi rad (a yaw spread that is "anything").
  double max_std_xy_m = 20.0;
  double max_std_yaw_rad = M_PI;
};

struct PlanarCovarianceResult {
  bool ok = false;
  double var_x_m2 = 0.0;      // covariance[0]
  double var_y_m2 = 0.0;      // covariance[7]
  double var_yaw_rad2 = 0.0;  // covariance[35]
  std::string reason;         // empty when ok
};

// `covariance`: 6x6 row-major (x, y, z, roll, pitch, yaw), as geometry_msgs/PoseWithCovariance;
// `size` must be 36. Only the x, y and yaw variances [0], [7], [35] are used and checked:
// finite, >= 0 (a zero variance is accepted: "exactly known"), std <= the options' maxima.
// The other entries are ignored.
PlanarCovarianceResult checkPlanarCovariance(const double* covariance, std::size_t size,
                                             const CovarianceOptions& options = {});

// True ("" reason) when the world point (x, y) lies inside `map`'s rectangle (its origin pose,
// width x height cells) grown by margin_m (>= 0) on every side; boundaries accepted. Refused with
// a reason for a non-finite point, an empty map, or a point outside. The map's cells are not
// looked at (an unknown or occupied cell is the planner's business).
struct MapBoundsResult {
  bool ok = false;
  std::string reason;
};
MapBoundsResult checkInsideMap(double x_m, double y_m, const common::OccupancyMap& map,
                               double margin_m);

}  // namespace mbot::geometry
