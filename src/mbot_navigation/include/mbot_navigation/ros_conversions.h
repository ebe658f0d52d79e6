// ROS message <-> mbot_core conversions shared by the navigation nodes.
#pragma once

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Quaternion.h>
#include <mbot_msgs/NavStatus.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/time.h>
#include <tf2_ros/buffer.h>

#include <string>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/geometry/pose2d.h"

namespace mbot_navigation {

// nav_msgs/OccupancyGrid -> OccupancyMap (origin yaw from the quaternion; the map must lie in
// the plane). False with *error on an inconsistent message (size, resolution, origin, values).
bool toOccupancyMap(const nav_msgs::OccupancyGrid& msg, mbot::common::OccupancyMap* map,
                    std::string* error);

double yawOf(const geometry_msgs::Quaternion& q);
geometry_msgs::Quaternion quaternionFromYaw(double yaw_rad);
// |q| within 1e-2 of 1 and finite: a real orientation. rviz always sends one; a zero
// quaternion means "no orientation" in mbot_msgs/PlanPath.
bool isUnitQuaternion(const geometry_msgs::Quaternion& q);

// The robot pose in `global_frame` from the latest tf (global_frame -> robot_frame). False with
// *error when tf has no such transform; *stamp is the transform's time.
bool lookupPose(const tf2_ros::Buffer& tf, const std::string& global_frame,
                const std::string& robot_frame, mbot::geometry::Pose2D* pose, ros::Time* stamp,
                std::string* error);

mbot_msgs::NavStatus makeStatus(const ros::Time& stamp, const std::string& state,
                                const std::string& message);

}  // namespace mbot_navigation
