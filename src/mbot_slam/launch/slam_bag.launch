<launch>
  <!-- SLAM tuning on a recorded bag: plays it with its clock into mbot_slam, with rviz. Change the
       sensor and action models live with `rosrun rqt_reconfigure rqt_reconfigure` (or
       `rosrun dynamic_reconfigure dynparam set /mbot_slam k1 0.01`). A bag needs /scan, /tf
       (odom -> base_link) and /tf_static (base_link -> laser); a map -> odom in it is dropped
       by the offline runner only, so record without one. -->
  <arg name="bag" doc="the bag to play (e.g. $(find mbot_slam)/../../bags/maze.bag)"/>
  <arg name="rate" default="1.0" doc="playback speed"/>
  <arg name="start" default="0.0" doc="seconds into the bag to start at"/>
  <arg name="play_args" default="" doc="more rosbag play options, e.g. --loop (the node restarts at each loop)"/>
  <arg name="mode" default="slam" doc="slam | localization | mapping"/>
  <arg name="map_file" default=""/>
  <arg name="x" default="0.0" doc="map-frame start pose (the simulator's bags: where the sim started)"/>
  <arg name="y" default="0.0"/>
  <arg name="yaw" default="0.0"/>
  <arg name="headless" default="false"/>
  <arg name="initial_std_xy_m" default="0.0"/>
  <arg name="initial_std_theta_rad" default="0.0"/>
  <arg name="backend" default="none" doc="none | graph: loop closure behind the particle filter (/slam/graph in rviz)"/>
  <arg name="overlay" default="" doc="a second mbot_slam config on top (e.g. mbot_bringup's mbot_slam_building.yaml for a building)"/>

  <param name="use_sim_time" value="true"/>
  <param name="robot_description" textfile="$(find mbot_description)/urdf/mbot_classic.urdf"/>

  <include file="$(find mbot_slam)/launch/slam_node.launch">
    <arg name="mode" value="$(arg mode)"/>
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="x" value="$(arg x)"/>
    <arg name="y" value="$(arg y)"/>
    <arg name="yaw" value="$(arg yaw)"/>
    <arg name="initial_std_xy_m" value="$(arg initial_std_xy_m)"/>
    <arg name="initial_std_theta_rad" value="$(arg initial_std_theta_rad)"/>
    <arg name="backend" value="$(arg backend)"/>
    <arg name="overlay" value="$(arg overlay)"/>
  </include>

  <node pkg="rosbag" type="play" name="player" output="screen"
        args="--clock --delay=1 --rate=$(arg rate) --start=$(arg start) $(arg play_args) $(arg bag)"/>

  <node unless="$(arg headless)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find mbot_slam)/rviz/slam.rviz"/>
</launch>
