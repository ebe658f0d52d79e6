// Localization health: should the robot trust its map-frame pose right now?
//
// Fed with successive robot poses in the map frame (e.g. tf map -> base_link, with their stamps),
// the SLAM particle cloud's covariance (/slam/pose) and the map's bounds, it decides
// healthy / lost with a one-line reason. Lost when, at a pose update:
//   - the pose is not finite,
//   - it moved further since the previous update than the robot can: distance >
//     max_speed_m_s * dt + jump_margin_m, or heading change > max_angular_speed_rad_s * dt +
//     jump_margin_rad (dt = stamp difference; the margins absorb SLAM's map -> odom corrections),
//   - its stamp went back in time,
//   - the last covariance has a non-finite or negative x/y/yaw variance, or a std above
//     max_std_xy_m / max_std_yaw_rad (the particles disagree),
//   - the pose is outside the map's rectangle plus map_margin_m (when a map was given).
// Once lost it reports healthy again only after every input has been healthy for
// recovery_hold_s of pose-stamp time without a break; the update that ends a loss has
// `recovered` set (callers replan from the new pose then: the old path was planned from a pose
// that is no longer believed).
//
// No clock is read: time is the pose stamps (seconds). A jump is judged against the previous
// update, so one jump (e.g. an accepted relocalisation) is one lost episode of recovery_hold_s.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/geometry/pose2d.h"

namespace mbot::navigation {

struct LocalizationHealthOptions {
  // Defaults as mbot_bringup/config/motion_controller.yaml (the reasons for the numbers are there).
  double max_speed_m_s = 0.8;            // the MBot Classic at full duty, plus 15 %
  double max_angular_speed_rad_s = 9.0;  // turning on the spot at full duty
  double jump_margin_m = 0.15;           // = the planner's min_clearance_m
  double jump_margin_rad = 0.3;
  double max_std_xy_m = 0.15;  // particle spread
  double max_std_yaw_rad = 0.25;
  double map_margin_m = 0.5;
  double recovery_hold_s = 0.5;
  // "" when valid, else one line per bad field: "<prefix><name>: must be ..., got ...".
  std::string validate(const std::string& prefix = "") const;
};

struct HealthVerdict {
  bool healthy = true;
  bool became_lost = false;  // this update turned healthy -> lost
  bool recovered = false;    // this update turned lost -> healthy
  std::string reason;        // why lost, or why still held lost ("" when healthy)
};

class LocalizationHealth {
 public:
  // Throws std::invalid_argument with options.validate() when the options are invalid.
  explicit LocalizationHealth(const LocalizationHealthOptions& options);

  // The map whose bounds the pose must lie in (only its geometry is kept).
  void setMap(const common::OccupancyMap& map);
  // SLAM covariance, 6x6 row-major (geometry_msgs/PoseWithCovariance), [0], [7], [35] used.
  // Judged at the next pose update; it stays in force until the next one.
  void setCovariance(const double* covariance, std::size_t size);
  // One robot pose in the map frame, stamp in seconds.
  HealthVerdict updatePose(const geometry::Pose2D& pose, double stamp_s);

  bool healthy() const { return !lost_; }
  // Why lost ("" when healthy).
  const std::string& reason() const { return reason_; }
  // Largest (distance - max_speed_m_s * dt) seen between updates, metres: how close normal
  // SLAM corrections come to jump_margin_m (for tuning and logs).
  double maxJumpExcessM() const { return max_jump_excess_m_; }
  double maxJumpExcessRad() const { return max_jump_excess_rad_; }
  // Forgets the previous pose and the loss (e.g. after the tf buffer was cleared).
  void reset();

 private:
  std::string check(const geometry::Pose2D& pose, double stamp_s);

  const LocalizationHealthOptions options_;
  std::optional<common::OccupancyMap> bounds_;
  std::string covariance_error_;
  std::optional<geometry::Pose2D> last_pose_;
  double last_stamp_s_ = 0.0;
  bool lost_ = false;
  std::string reason_;
  std::string lost_because_;
  std::optional<double> healthy_since_s_;
  double max_jump_excess_m_ = -1e9;
  double max_jump_excess_rad_ = -1e9;
};

}  // namespace mbot::navigation
