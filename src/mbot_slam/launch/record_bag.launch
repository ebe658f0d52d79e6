<launch>
  <!-- Records one SLAM bag from the simulator (used by scripts/record_bags.py, which makes the
       bags in bags/): the simulated MBot headless, driven either through waypoints on the ground
       truth (waypoint_drive.py) or around the seed's 1 m square (drive_square). The recording
       ends when the drive ends. -->
  <arg name="bag" doc="output bag path"/>
  <arg name="world" default="maze"/>
  <arg name="x" default="0.0"/>
  <arg name="y" default="0.0"/>
  <arg name="yaw" default="0.0"/>
  <arg name="rtf" default="2.0"/>
  <arg name="seed" default="1"/>
  <arg name="drive" default="waypoints" doc="waypoints | square"/>
  <arg name="waypoints_file" default="" doc="YAML with `waypoints: [[x, y], ...]` (drive:=waypoints)"/>
  <arg name="linear_mps" default="0.25"/>
  <arg name="angular_radps" default="1.5"/>
  <arg name="laps" default="4" doc="laps of the square (drive:=square)"/>

  <include file="$(find mbot_bringup)/launch/sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="x" value="$(arg x)"/>
    <arg name="y" value="$(arg y)"/>
    <arg name="yaw" value="$(arg yaw)"/>
    <arg name="rtf" value="$(arg rtf)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="headless" value="true"/>
    <arg name="map_to_odom" value="false"/>
  </include>

  <node pkg="rosbag" type="record" name="record" output="screen"
        args="--lz4 -O $(arg bag) /scan /odom /tf /tf_static /imu /mbot/encoders /mbot_sim/ground_truth /mbot_sim/collisions"/>

  <node if="$(eval drive == 'waypoints')" pkg="mbot_slam" type="waypoint_drive.py"
        name="waypoint_drive" output="screen" required="true">
    <rosparam command="load" file="$(arg waypoints_file)"/>
    <param name="linear_mps" value="$(arg linear_mps)"/>
    <param name="angular_radps" value="$(arg angular_radps)"/>
  </node>
  <node if="$(eval drive == 'square')" pkg="mbot_teleop" type="drive_square" name="drive_square"
        output="screen" required="true">
    <param name="laps" value="$(arg laps)"/>
  </node>
</launch>
