// nav_msgs/OccupancyGrid <-> mbot::common::OccupancyMap, shared by the mbot_slam node, the
// map_server node and the map_saver command.
//
// Both use nav_msgs' layout, so the cells are copied as they are: data[row * width + col], row 0
// at the origin (the bottom row of a map_server image). The origin's yaw travels as a quaternion
// about +z.
#pragma once

#include <nav_msgs/OccupancyGrid.h>
#include <ros/time.h>

#include <string>

#include "mbot_core/common/occupancy_map.h"

namespace mbot_slam {

// header.frame_id = frame_id, header.stamp = info.map_load_time = stamp.
nav_msgs::OccupancyGrid toOccupancyGrid(const mbot::common::OccupancyMap& map,
                                        const std::string& frame_id, const ros::Time& stamp);

// An untrusted grid (whatever arrived on a topic) -> map. False with *error naming the field,
// *out untouched, when: width or height is 0 or above 2^31-1; data does not hold width x height
// cells; info.resolution is not finite and > 0; the origin is not finite or not level (its
// quaternion tilted out of the plane, as mbot::geometry::checkPlanarPose judges it; an all-zero
// quaternion, as a default-constructed message has, is taken as yaw 0). Cell values
// are not judged here (any int8 is a value map_saver classifies).
bool fromOccupancyGrid(const nav_msgs::OccupancyGrid& msg, mbot::common::OccupancyMap* out,
                       std::string* error);

}  // namespace mbot_slam
