<?xml version="1.0"?>
<package format="2">
  <name>mbot_driver</name>
  <version>0.1.0</version>
  <description>Serial bridge between ROS and the MBot's Raspberry Pi Pico, speaking the stock MBot
    firmware wire protocol: /cmd_vel to the Pico, encoders, IMU, wheel speeds, duty and battery back.</description>
  <maintainer email="mbot@example.org">MBot ROS suite developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>std_srvs</depend>
  <depend>mbot_msgs</depend>
  <depend>mbot_core</depend>
  <depend>mbot_ros_common</depend>
  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>gtest</test_depend>
</package>
