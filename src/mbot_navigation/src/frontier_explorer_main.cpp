// frontier_explorer node entry point (see mbot_navigation/explorer_node.h).
#include <ros/ros.h>

#include <stdexcept>

#include "mbot_navigation/explorer_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "frontier_explorer");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  mbot_navigation::ExplorerNodeOptions options;
  std::string error;
  if (!mbot_navigation::loadExplorerOptions(pnh, &options, &error)) {
    ROS_FATAL("frontier_explorer: %s", error.c_str());
    return 1;
  }
  try {
    mbot_navigation::ExplorerNode node(nh, pnh, options);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("frontier_explorer: %s", e.what());
    return 1;
  }
  return 0;
}
