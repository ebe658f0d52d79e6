# mbot_slam at building scale (real CARMEN logs such as MIT-CSAIL and Freiburg 079; csail_graph.test,
# freiburg.test): an overlay on mbot_slam.yaml, loaded after it:
#   slam_offline BAG --out DIR --config mbot_slam.yaml --config mbot_slam_building.yaml
#   (the node: a second <rosparam file=... command="load"/> in its namespace after mbot_slam.yaml)
# Measured in src/mbot_slam/README.md ("Pose-graph back end").
max_range_m: 15.0         # a building's corridors are long: 5 m (the MBot's small worlds) leaves
                          # the matcher too little wall to hold on to
odom_max_speed_m_s: 10.0  # the raw CSAIL odometry has steps faster than 1.5 m/s (up to 0.95 m in
                          # 0.21 s) which the default takes for odometry restarts (the filter
                          # then rebases and loses its track there)
backend: graph            # loop closure
graph/local_override_margin: 0.0  # a jumpy front end: the local match replaces its motion
# Denser points for the back end's matches (the defaults 0.05 / 0.1 m): the local chain is finer
# where the relative error is scored. CSAIL seeds 1-5, ATE 0.094 / 0.095 / 0.086 / 0.095 / 0.099
# -> 0.078 / 0.093 / 0.093 / 0.081 / 0.082 m, relative 0.0314 / 0.0317 / 0.0318 / 0.0314 / 0.0318
# -> 0.0299 / 0.0297 / 0.0295 / 0.0295 / 0.0299 m, 45x -> 24x real time; Freiburg 0.074 / 0.073 /
# 0.077 -> 0.074 / 0.075 / 0.080 m (src/mbot_slam/README.md, "Pose-graph back end")
graph/point_spacing_m: 0.015       # the stored hit points of each keyframe
graph/local_query_spacing_m: 0.04  # the new scan's points matched against the local submap
l_occ_range_m: 0.0        # every hit adds l_occ: mbot_slam.yaml's 2.5 m (far hits weigh less, for
                          # the simulator's 10 m office maps) costs a building's long corridors
                          # their far walls. 2.5 -> 0: CSAIL ATE 0.096 / 0.105 / 0.095 -> 0.094 /
                          # 0.095 / 0.086 m (seeds 1-3; relative 0.031 -> 0.031-0.032 m), Freiburg
                          # 0.076 / 0.074 / 0.078 -> 0.074 / 0.073 / 0.077 m
