<launch>
  <!-- The mbot_slam node alone, with mbot_bringup's config (included by slam.launch,
       slam_bag.launch and robot use). -->
  <arg name="mode" default="slam" doc="slam | localization | mapping"/>
  <arg name="map_file" default="" doc="localization: a map_server YAML"/>
  <arg name="x" default="0.0" doc="start pose in the map frame (m)"/>
  <arg name="y" default="0.0"/>
  <arg name="yaw" default="0.0"/>
  <arg name="config" default="$(find mbot_bringup)/config/mbot_slam.yaml"/>
  <arg name="overlay" default="" doc="a second config loaded on top, e.g. $(find mbot_bringup)/config/mbot_slam_building.yaml (with backend:=graph) for a building's log"/>
  <arg name="initial_std_xy_m" default="0.0" doc="first particle cloud's spread (m)"/>
  <arg name="initial_std_theta_rad" default="0.0"/>
  <arg name="backend" default="none" doc="none | graph: the pose-graph back end (loop closure; slam and mapping modes)"/>

  <!-- respawn: a restarted node resumes its map and pose (state_dir in the config). -->
  <node pkg="mbot_slam" type="mbot_slam" name="mbot_slam" output="screen" respawn="true">
    <rosparam command="load" file="$(arg config)"/>
    <rosparam if="$(eval overlay != '')" command="load" file="$(arg overlay)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="map_file" value="$(arg map_file)"/>
    <param name="initial_x_m" value="$(arg x)"/>
    <param name="initial_y_m" value="$(arg y)"/>
    <param name="initial_yaw_rad" value="$(arg yaw)"/>
    <param name="initial_std_xy_m" value="$(arg initial_std_xy_m)"/>
    <param name="initial_std_theta_rad" value="$(arg initial_std_theta_rad)"/>
    <param name="backend" value="$(arg backend)"/>
  </node>
</launch>
