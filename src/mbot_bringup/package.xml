<?xml version="1.0"?>
<package format="2">
  <name>mbot_bringup</name>
  <version>0.1.0</version>
  <description>Launch files, per-node configuration (YAML) and rviz configurations of the MBot suite.</description>
  <maintainer email="mbot@example.org">MBot ROS suite developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>mbot_driver</exec_depend>
  <exec_depend>mbot_odometry</exec_depend>
  <exec_depend>mbot_sim</exec_depend>
  <exec_depend>mbot_description</exec_depend>
  <exec_depend>mbot_teleop</exec_depend>
  <exec_depend>mbot_lidar</exec_depend>
  <exec_depend>mbot_slam</exec_depend>
  <exec_depend>mbot_navigation</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>python3-rospkg</test_depend>
  <test_depend>python3-yaml</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
</package>
