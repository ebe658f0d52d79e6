#include "mbot_slam/map_conversion.h"

#include <cmath>
#include <cstdint>
#include <limits>

#include "mbot_core/geometry/pose_input.h"

namespace mbot_slam {

nav_msgs::OccupancyGrid toOccupancyGrid(const mbot::common::OccupancyMap& map,
                                        const std::string& frame_id, const ros::Time& stamp) {
  nav_msgs::OccupancyGrid msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = frame_id;
  msg.info.map_load_time = stamp;
  msg.info.resolution = static_cast<float>(map.resolution_m);
  msg.info.width = static_cast<uint32_t>(map.width);
  msg.info.height = static_cast<uint32_t>(map.height);
  msg.info.origin.position.x = map.origin_x_m;
  msg.info.origin.position.y = map.origin_y_m;
  msg.info.origin.orientation.z = std::sin(map.origin_yaw_rad / 2.0);
  msg.info.origin.orientation.w = std::cos(map.origin_yaw_rad / 2.0);
  msg.data = map.cells;
  return msg;
}

bool fromOccupancyGrid(const nav_msgs::OccupancyGrid& msg, mbot::common::OccupancyMap* out,
                       std::string* error) {
  auto fail = [error](const std::string& why) {
    if (error != nullptr) *error = why;
    return false;
  };
  const uint64_t width = msg.info.width;
  const uint64_t height = msg.info.height;
  constexpr uint64_t kMaxSide = std::numeric_limits<int>::max();
  if (width == 0 || height == 0 || width > kMaxSide || height > kMaxSide) {
    return fail("the grid is " + std::to_string(width) + " x " + std::to_string(height) +
                " cells (info.width and info.height must be 1.." + std::to_string(kMaxSide) + ")");
  }
  if (msg.data.size() != width * height) {
    return fail("info.width x info.height = " + std::to_string(width) + " x " +
                std::to_string(height) + " = " + std::to_string(width * height) +
                " cells, but data holds " + std::to_string(msg.data.size()));
  }
  const double resolution = msg.info.resolution;
  if (!std::isfinite(resolution) || !(resolution > 0.0)) {
    return fail("info.resolution = " + std::to_string(resolution) + " must be finite and > 0");
  }
  const geometry_msgs::Pose& o = msg.info.origin;
  // An all-zero quaternion is an orientation nobody set (a default-constructed message): yaw 0.
  const bool unset = o.orientation.x == 0.0 && o.orientation.y == 0.0 && o.orientation.z == 0.0 &&
                     o.orientation.w == 0.0;
  const mbot::geometry::PlanarPoseResult origin = mbot::geometry::checkPlanarPose(
      {o.position.x, o.position.y, o.position.z, o.orientation.x, o.orientation.y, o.orientation.z,
       unset ? 1.0 : o.orientation.w});
  if (!origin.ok) return fail("info.origin: " + origin.reason);

  mbot::common::OccupancyMap map;
  map.width = static_cast<int>(width);
  map.height = static_cast<int>(height);
  map.resolution_m = resolution;
  map.origin_x_m = origin.x_m;
  map.origin_y_m = origin.y_m;
  map.origin_yaw_rad = origin.yaw_rad;
  map.cells = msg.data;
  *out = std::move(map);
  return true;
}

}  // namespace mbot_slam
