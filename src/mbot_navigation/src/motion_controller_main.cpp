// motion_controller node entry point (see mbot_navigation/controller_node.h).
#include <ros/ros.h>

#include <stdexcept>

#include "mbot_navigation/controller_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "motion_controller");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  mbot_navigation::ControllerNodeOptions options;
  std::string error;
  if (!mbot_navigation::loadControllerOptions(pnh, &options, &error)) {
    ROS_FATAL("motion_controller: %s", error.c_str());
    return 1;
  }
  try {
    mbot_navigation::ControllerNode node(nh, pnh, options);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("motion_controller: %s", e.what());
    return 1;
  }
  return 0;
}
