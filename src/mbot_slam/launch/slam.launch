<launch>
  <!-- SLAM on the simulated MBot: mbot_sim + driver + odometry (sim.launch, without its static
       map -> odom) + mbot_slam + rviz with the SLAM view. Drive it with
       `rosrun mbot_teleop teleop_keyboard` or rviz's tools; the map frame is the world frame
       (the node starts at the simulator's start pose). -->
  <arg name="world" default="maze" doc="a world in mbot_sim/worlds (maze, arena, office)"/>
  <arg name="world_file" default="$(find mbot_sim)/worlds/$(arg world).yaml"/>
  <arg name="mode" default="slam" doc="slam | localization | mapping"/>
  <arg name="map_file" default="" doc="localization: a map_server YAML (e.g. a saved map)"/>
  <arg name="x" default="0.0" doc="start pose in the world (m)"/>
  <arg name="y" default="0.0"/>
  <arg name="yaw" default="0.0"/>
  <arg name="rtf" default="1.0" doc="real-time factor"/>
  <arg name="seed" default="1"/>
  <arg name="headless" default="false" doc="true: no rviz"/>
  <arg name="initial_std_xy_m" default="0.0"/>
  <arg name="initial_std_theta_rad" default="0.0"/>
  <arg name="backend" default="none" doc="none | graph: loop closure behind the particle filter (/slam/graph in rviz)"/>
  <arg name="port" default="/tmp/mbot_sim_lcm" doc="simulated Pico port (tests and a second stack need their own)"/>

  <include file="$(find mbot_bringup)/launch/sim.launch">
    <arg name="world_file" value="$(arg world_file)"/>
    <arg name="x" value="$(arg x)"/>
    <arg name="y" value="$(arg y)"/>
    <arg name="yaw" value="$(arg yaw)"/>
    <arg name="rtf" value="$(arg rtf)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="port" value="$(arg port)"/>
    <arg name="headless" value="true"/>
    <arg name="map_to_odom" value="false"/>
  </include>

  <include file="$(find mbot_slam)/launch/slam_node.launch">
    <arg name="mode" value="$(arg mode)"/>
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="x" value="$(arg x)"/>
    <arg name="y" value="$(arg y)"/>
    <arg name="yaw" value="$(arg yaw)"/>
    <arg name="initial_std_xy_m" value="$(arg initial_std_xy_m)"/>
    <arg name="initial_std_theta_rad" value="$(arg initial_std_theta_rad)"/>
    <arg name="backend" value="$(arg backend)"/>
  </include>

  <node unless="$(arg headless)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find mbot_slam)/rviz/slam.rviz"/>
</launch>
