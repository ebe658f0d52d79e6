// Scan preparation: a sensor_msgs/LaserScan-shaped scan -> LaserRays (every usable ray as a
// segment in the body frame at one reference time), applying the laser's mounting pose and,
// optionally, de-skew: each ray is placed where the robot was when THAT ray was fired.
//
// Why de-skew: a lidar sweep takes 1 / rate (0.1-0.2 s). A robot turning at 2-3 rad/s turns
// 0.2-0.6 rad during it, so treating every ray as fired from one pose bends straight walls
// into arcs and doubles them in the map.
//
// Geometry. Ray k has bearing angle_min + k * angle_increment in the laser frame (the
// increment may be negative: the ROS RPLidar driver lists rays clockwise) and was fired at
// t_k = stamp_s + k * time_increment. With de-skew, from an OdomHistory of base_link in odom:
//   laser_k = between(odom(t_ref), odom(t_k)) (+) mount
//   origin  = laser_k position, end = laser_k (+) (length along the bearing)
// i.e. body frame at the reference time t_ref. Without de-skew every ray uses laser = mount.
//
// Reference time. The caller chooses t_ref and must look up the body pose in the map at that
// same time (LaserRays::stamp_s = t_ref). The ROS nodes use the time of the newest ray,
// latestRayTime(scan) (stamp + (n - 1) * time_increment for a positive increment): it is
// the first instant at which the whole scan exists, so tf / the odometry history reach it
// with the least waiting. Any t_ref covered by the history works (e.g. stamp_s).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "mbot_core/common/laser_rays.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/slam/odom_history.h"

namespace mbot::slam {

// The fields of sensor_msgs/LaserScan that preparation needs (ROS-free; sim::Scan has the
// same fields).
struct LaserScan {
  double stamp_s = 0.0;          // time of the first ray, ranges[0] (s)
  double angle_min = 0.0;        // bearing of ranges[0] in the laser frame (rad)
  double angle_increment = 0.0;  // between consecutive rays (rad; may be negative)
  double time_increment = 0.0;   // between consecutive rays (s; 0 = unknown; may be negative)
  double range_min = 0.0;        // sensor limits (m); range_max may be +inf
  double range_max = 0.0;
  std::vector<float> ranges;  // m; +inf = no return, NaN = invalid
};

// The latest ray time of the scan: stamp_s + max(0, (n - 1) * time_increment).
double latestRayTime(const LaserScan& scan);

enum class OutOfHistoryPolicy {
  // De-skew only when the history covers t_ref and every usable ray's time; otherwise the whole
  // scan is prepared without de-skew (all rays at the reference pose), as a scan would be
  // without odometry.
  kFallBackToNoDeskew,
  // Drop the rays whose time the history does not cover (all of them if it does not cover
  // t_ref), de-skew the rest: never a skewed ray, but possibly a partial scan.
  kSkipRays,
};

struct ScanPreparationOptions {
  // Same rules as MapperOptions. Rays are used out to min(max_range_m, scan range_max); a
  // return beyond it (or +inf, or >= range_max) is "no return": a non-hit ray to that length.
  double max_range_m = 5.0;
  // Returns below max(min_range_m, scan range_min), NaN and -inf are skipped (counted).
  double min_range_m = 0.0;
  // A true no-return (+inf, or >= the scan's range_max: RPLidar dropouts on dark or glancing
  // surfaces) says nothing reliable about free space: such a ray is kept only out to
  // min(no_return_clear_m, max_range_m, range_max), and dropped (counted in
  // rays_no_return_dropped, not in rays_skipped) when that is 0. A return beyond max_range_m
  // (below range_max) did travel that far and still clears out to max_range_m. The default
  // (+inf) clears no-returns out to max_range_m, as before this option existed; >= 0.
  double no_return_clear_m = std::numeric_limits<double>::infinity();
  bool deskew = true;  // use the odometry history when one is given
  OutOfHistoryPolicy out_of_history = OutOfHistoryPolicy::kFallBackToNoDeskew;

  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

enum class DeskewStatus {
  kApplied,         // every ray in the result was de-skewed
  kOff,             // options.deskew is false or no history was given
  kNoRayTiming,     // time_increment is 0 or not finite: ray times unknown
  kOutsideHistory,  // the history did not cover t_ref or some ray times (see the policy)
  kScanRejected,    // the whole scan was rejected (bad geometry or reference time)
};

struct ScanPreparationStats {
  DeskewStatus deskew = DeskewStatus::kOff;
  // Usable rays whose time (or, when t_ref itself is not covered, every usable ray) the
  // history did not cover; 0 when no de-skew was attempted. With kSkipRays they are also
  // counted in LaserRays::rays_skipped.
  int rays_outside_history = 0;
  int rays_hit = 0;        // rays in the result with hit = true
  int rays_no_return = 0;  // rays in the result with hit = false
  // True no-returns left out because no_return_clear_m = 0 (not in rays_skipped).
  int rays_no_return_dropped = 0;

  bool deskewApplied() const { return deskew == DeskewStatus::kApplied; }
};

class ScanPreparer {
 public:
  // `options` must be valid; throws std::invalid_argument with validate()'s message otherwise.
  explicit ScanPreparer(const ScanPreparationOptions& options);

  const ScanPreparationOptions& options() const { return options_; }

  // Replaces *out (reusing its storage) with the prepared scan: out->stamp_s = reference_time_s,
  // rays in the body frame at that time. laser_in_body is the laser frame in base_link (m, rad;
  // e.g. yaw pi on the MBot). odom may be null (no de-skew). Rays are kept in scan order.
  // A non-finite angle_min / angle_increment / mount / reference time, or a NaN range_min /
  // range_max, rejects the whole scan: no rays, all counted in rays_skipped, status
  // kScanRejected. Never throws; `out` must not be null.
  ScanPreparationStats prepare(const LaserScan& scan, const geometry::Pose2D& laser_in_body,
                               double reference_time_s, const OdomHistory* odom,
                               common::LaserRays* out) const;

 private:
  const ScanPreparationOptions options_;
};

// One-shot ScanPreparer(options).prepare(...): validates `options` on every call (throws
// std::invalid_argument like the constructor). Prefer a long-lived ScanPreparer in a node.
ScanPreparationStats prepareScan(const LaserScan& scan, const geometry::Pose2D& laser_in_body,
                                 double reference_time_s, const OdomHistory* odom,
                                 const ScanPreparationOptions& options, common::LaserRays* out);

}  // namespace mbot::slam
