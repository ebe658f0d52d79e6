// astar_planner node entry point (see mbot_navigation/planner_node.h).
#include <ros/ros.h>

#include <stdexcept>

#include "mbot_navigation/planner_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "astar_planner");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  mbot_navigation::PlannerNodeOptions options;
  std::string error;
  if (!mbot_navigation::loadPlannerOptions(pnh, &options, &error)) {
    ROS_FATAL("astar_planner: %s", error.c_str());
    return 1;
  }
  try {
    mbot_navigation::PlannerNode node(nh, pnh, options);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("astar_planner: %s", e.what());
    return 1;
  }
  return 0;
}
