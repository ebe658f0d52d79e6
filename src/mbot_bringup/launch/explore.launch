<launch>
  <!-- The main job (`make run`): the MBot explores a world from nothing with SLAM, the A*
       planner, the motion controller and the frontier explorer, returns to its start, saves the
       map (PGM + YAML) and a PNG of map and trajectory into output_dir and prints a one-line
       summary; then everything shuts down. With robot:=true it explores a real room.
       move_base (the /move_base action, /move_base/make_plan) comes with navigate.launch; the
       explorer gives its goals to astar_planner directly, and the planner's one active goal is
       the last one given by anyone (launch_docs/explore.md). -->
  <arg name="robot" default="false" doc="true: the real MBot instead of mbot_sim"/>
  <arg name="world" default="maze" doc="simulator world in mbot_sim/worlds (maze, arena, office)"/>
  <arg name="world_file" default="$(find mbot_sim)/worlds/$(arg world).yaml"/>
  <arg name="x" default="0.0" doc="start pose (m, rad)"/>
  <arg name="y" default="0.0"/>
  <arg name="yaw" default="0.0"/>
  <arg name="rtf" default="1.0" doc="simulator real-time factor"/>
  <arg name="seed" default="1" doc="simulator random seed"/>
  <arg name="headless" default="false" doc="true: no rviz"/>
  <arg name="port" default="/tmp/mbot_sim_lcm"/>
  <arg name="output_dir" default="$(env HOME)/.ros/mbot_explore" doc="map.yaml/.pgm, explore.png"/>
  <arg name="report_file" default="" doc="also write the summary as JSON here"/>
  <arg name="timeout_s" default="900" doc="give up after this much sim time"/>
  <arg name="exit_when_done" default="true" doc="shut everything down after the report"/>
  <arg name="slam_max_range_m" default="10.0" doc="mbot_slam's max_range_m while exploring (its
       mbot_slam.yaml has 5 m): rooms are mapped from their doorways, along a corridor from its
       end (launch_docs/explore.md: office 314-340 -> 294-305 s to done)"/>
  <arg name="params_file" default="" doc="optional YAML of node parameters loaded last (overrides
       the config files), e.g. {frontier_explorer: {goal_reached_radius_m: 0.3}}"/>

  <include file="$(find mbot_bringup)/launch/navigate.launch">
    <arg name="robot" value="$(arg robot)"/>
    <arg name="world_file" value="$(arg world_file)"/>
    <arg name="x" value="$(arg x)"/>
    <arg name="y" value="$(arg y)"/>
    <arg name="yaw" value="$(arg yaw)"/>
    <arg name="rtf" value="$(arg rtf)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="port" value="$(arg port)"/>
    <arg name="headless" value="$(arg headless)"/>
  </include>

  <param name="mbot_slam/max_range_m" value="$(arg slam_max_range_m)"/>

  <node pkg="mbot_navigation" type="frontier_explorer" name="frontier_explorer" output="screen"
        respawn="true">
    <rosparam command="load" file="$(find mbot_bringup)/config/frontier_explorer.yaml"/>
  </node>

  <node pkg="mbot_navigation" type="mission_report.py" name="mission_report" output="screen"
        required="$(arg exit_when_done)">
    <param name="world_file" value="$(arg world_file)" unless="$(arg robot)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="report_file" value="$(arg report_file)"/>
    <param name="timeout_s" value="$(arg timeout_s)"/>
    <param name="exit_when_done" value="$(arg exit_when_done)"/>
    <param name="home_x" value="$(arg x)"/>
    <param name="home_y" value="$(arg y)"/>
  </node>

  <rosparam command="load" file="$(arg params_file)" if="$(eval arg('params_file') != '')"/>
</launch>
