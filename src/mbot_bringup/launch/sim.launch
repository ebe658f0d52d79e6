<launch>
  <!-- The simulated MBot: mbot_sim (the firmware core in the loop, on a pty) + mbot_driver +
       odometry + robot model, and rviz unless headless. No SLAM yet: map -> odom is the robot's
       start pose, so odometry drift shows against the world and the ground truth. -->
  <arg name="world" default="maze" doc="a world in mbot_sim/worlds (maze, arena, office)"/>
  <arg name="world_file" default="$(find mbot_sim)/worlds/$(arg world).yaml"
       doc="any map_server YAML, e.g. ../shared/datasets/willow_garage_map/*.yaml"/>
  <arg name="rtf" default="1.0" doc="real-time factor (simulated seconds per wall second)"/>
  <arg name="seed" default="1" doc="random seed of the simulation"/>
  <arg name="x" default="0.0" doc="start pose in the world frame (m)"/>
  <arg name="y" default="0.0" doc="start pose in the world frame (m)"/>
  <arg name="yaw" default="0.0" doc="start heading (rad)"/>
  <arg name="headless" default="false" doc="true: no rviz"/>
  <arg name="port" default="/tmp/mbot_sim_lcm" doc="where the simulated Pico's data port appears"/>
  <arg name="odometry_mode" default="gyrodometry" doc="encoder | gyro | gyrodometry"/>
  <arg name="rviz_config" default="$(find mbot_bringup)/rviz/mbot.rviz"/>
  <arg name="map_to_odom" default="true"
       doc="publish a static map -> odom at the start pose (false when SLAM publishes it)"/>

  <param name="use_sim_time" value="true"/>

  <node pkg="mbot_sim" type="mbot_sim" name="mbot_sim" output="screen" required="true">
    <rosparam command="load" file="$(find mbot_bringup)/config/mbot_sim.yaml"/>
    <param name="world_file" value="$(arg world_file)"/>
    <param name="port" value="$(arg port)"/>
    <param name="rtf" value="$(arg rtf)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="initial_x_m" value="$(arg x)"/>
    <param name="initial_y_m" value="$(arg y)"/>
    <param name="initial_yaw_rad" value="$(arg yaw)"/>
  </node>

  <include file="$(find mbot_bringup)/launch/include/base.launch">
    <arg name="port" value="$(arg port)"/>
    <arg name="odometry_mode" value="$(arg odometry_mode)"/>
  </include>

  <node if="$(arg map_to_odom)" pkg="tf2_ros" type="static_transform_publisher" name="map_to_odom"
        args="$(arg x) $(arg y) 0 $(arg yaw) 0 0 map odom"/>

  <node unless="$(arg headless)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"/>
</launch>
