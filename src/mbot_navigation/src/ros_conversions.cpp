#include "mbot_navigation/ros_conversions.h"

#include <tf2/exceptions.h>

#include <cmath>
#include <sstream>

namespace mbot_navigation {

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

geometry_msgs::Quaternion quaternionFromYaw(double yaw_rad) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw_rad);
  q.w = std::cos(0.5 * yaw_rad);
  return q;
}

bool isUnitQuaternion(const geometry_msgs::Quaternion& q) {
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  return std::isfinite(n) && std::fabs(n - 1.0) < 1e-2;
}

bool toOccupancyMap(const nav_msgs::OccupancyGrid& msg, mbot::common::OccupancyMap* map,
                    std::string* error) {
  std::ostringstream why;
  const auto& info = msg.info;
  const auto& o = info.origin;
  if (info.width == 0 || info.height == 0) {
    why << "empty map (" << info.width << " x " << info.height << ")";
  } else if (msg.data.size() != static_cast<size_t>(info.width) * info.height) {
    why << "map data has " << msg.data.size() << " cells, width x height = " << info.width << " x "
        << info.height;
  } else if (!std::isfinite(info.resolution) || info.resolution <= 0.0f) {
    why << "map resolution " << info.resolution << " is not positive";
  } else if (!std::isfinite(o.position.x) || !std::isfinite(o.position.y) ||
             !isUnitQuaternion(o.orientation)) {
    why << "map origin is not a finite pose";
  } else if (std::fabs(o.orientation.x) > 1e-3 || std::fabs(o.orientation.y) > 1e-3) {
    why << "map origin is tilted out of the plane";
  }
  if (!why.str().empty()) {
    *error = why.str();
    return false;
  }
  map->width = static_cast<int>(info.width);
  map->height = static_cast<int>(info.height);
  map->resolution_m = info.resolution;
  map->origin_x_m = o.position.x;
  map->origin_y_m = o.position.y;
  map->origin_yaw_rad = yawOf(o.orientation);
  map->cells.assign(msg.data.begin(), msg.data.end());
  // Values outside -1..100 are treated as unknown (nav_msgs defines no others).
  for (auto& c : map->cells) {
    if (c < -1 || c > 100) c = mbot::common::kUnknownCell;
  }
  return true;
}

bool lookupPose(const tf2_ros::Buffer& tf, const std::string& global_frame,
                const std::string& robot_frame, mbot::geometry::Pose2D* pose, ros::Time* stamp,
                std::string* error) {
  try {
    const geometry_msgs::TransformStamped t =
        tf.lookupTransform(global_frame, robot_frame, ros::Time(0));
    pose->x = t.transform.translation.x;
    pose->y = t.transform.translation.y;
    pose->theta = yawOf(t.transform.rotation);
    *stamp = t.header.stamp;
    if (!std::isfinite(pose->x) || !std::isfinite(pose->y) || !std::isfinite(pose->theta)) {
      *error = "tf " + global_frame + " -> " + robot_frame + " is not finite";
      return false;
    }
    return true;
  } catch (const tf2::TransformException& e) {
    *error = "no tf " + global_frame + " -> " + robot_frame + ": " + e.what();
    return false;
  }
}

mbot_msgs::NavStatus makeStatus(const ros::Time& stamp, const std::string& state,
                                const std::string& message) {
  mbot_msgs::NavStatus s;
  s.header.stamp = stamp;
  s.state = state;
  s.message = message;
  return s;
}

}  // namespace mbot_navigation
