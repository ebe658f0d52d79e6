// motion_controller: follows /plan with the seed's "smart" polar controller (seed report II-A-2).
//
// Subscribes  /plan (nav_msgs/Path; an empty path cancels and stops the robot)
// tf          <global_frame> -> <robot_frame> (map -> base_link), read every control period
// Publishes   /cmd_vel (geometry_msgs/Twist), ~status (mbot_msgs/NavStatus, latched)
// Parameters  mbot_bringup/config/motion_controller.yaml; gains that violate the strong stability
//             condition (seed Eq. 5) stop the node at start-up, naming the inequality.
//
// The robot stops (zero /cmd_vel) at the goal, when the plan is cancelled, and whenever the pose
// is older than pose_timeout_s (it drives on once the pose is fresh again). After stopping it
// sends zeros for stop_hold_s, then goes quiet so teleop can drive.
#pragma once

#include <geometry_msgs/Twist.h>
#include <mbot_msgs/NavStatus.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <string>

#include "mbot_core/navigation/motion_controller.h"

namespace mbot_navigation {

struct ControllerNodeOptions {
  std::string global_frame = "map";
  std::string robot_frame = "base_link";
  double control_rate_hz = 20.0;
  double pose_timeout_s = 0.5;
  double stop_hold_s = 0.5;
  bool use_goal_heading = true;  // turn to the goal's orientation (when the plan has one)
  mbot::navigation::MotionControllerOptions controller;
};

// Reads and validates ~parameters (including seed Eq. 5); false with a message naming the key
// or the violated inequality.
bool loadControllerOptions(const ros::NodeHandle& pnh, ControllerNodeOptions* options,
                           std::string* error);

class ControllerNode {
 public:
  ControllerNode(ros::NodeHandle nh, ros::NodeHandle pnh, const ControllerNodeOptions& options);

 private:
  void onPlan(const nav_msgs::Path::ConstPtr& msg);
  void onTimer(const ros::TimerEvent& event);
  void setState(const std::string& state, const std::string& message, double distance_m,
                bool force = false);
  void publishZero(const ros::Time& now);

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  const ControllerNodeOptions options_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener tf_listener_;
  ros::Subscriber plan_sub_;
  ros::Publisher cmd_pub_;
  ros::Publisher status_pub_;
  ros::Timer timer_;

  mbot::navigation::MotionController controller_;
  geometry_msgs::PoseStamped goal_;
  ros::Time last_update_;
  ros::Time stopped_at_;       // when the robot was last told to stop
  bool moving_ = false;        // non-zero commands were sent since the last stop
  bool holding_stop_ = false;  // sending zeros until stopped_at_ + stop_hold_s
  std::string state_;
  ros::Time last_status_;
};

}  // namespace mbot_navigation
