<?xml version="1.0"?>
<package format="2">
  <name>mbot_slam</name>
  <version>0.1.0</version>
  <description>Occupancy-grid mapping, Monte Carlo localization and SLAM for the MBot (seed report II-B),
    with rosbag tools for tuning: an offline runner, evaluation plots, a parameter sweep and a CARMEN
    log converter.</description>
  <maintainer email="mbot@example.com">MBot ROS suite developers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>mbot_core</depend>
  <depend>mbot_ros_common</depend>
  <depend>mbot_msgs</depend>
  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>visualization_msgs</depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
</package>
