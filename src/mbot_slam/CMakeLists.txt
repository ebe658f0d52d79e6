cmake_minimum_required(VERSION 3.10)
project(mbot_slam)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS roscpp rosbag sensor_msgs nav_msgs geometry_msgs std_msgs
             std_srvs tf2 tf2_ros tf2_msgs tf2_geometry_msgs dynamic_reconfigure visualization_msgs
             mbot_core mbot_msgs mbot_ros_common)

generate_dynamic_reconfigure_options(cfg/Slam.cfg)
catkin_package()

# ROS types but no roscore: shared by the node and the offline runner.
add_library(mbot_slam_pipeline src/slam_params.cpp src/slam_pipeline.cpp src/map_conversion.cpp)
target_include_directories(mbot_slam_pipeline PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(mbot_slam_pipeline PUBLIC ${catkin_LIBRARIES})
target_compile_options(mbot_slam_pipeline PRIVATE -Wall -Wextra -Werror)
add_dependencies(mbot_slam_pipeline ${catkin_EXPORTED_TARGETS})

add_executable(slam_offline src/slam_offline.cpp)
target_link_libraries(slam_offline mbot_slam_pipeline)
target_compile_options(slam_offline PRIVATE -Wall -Wextra -Werror)

add_executable(mbot_slam src/slam_node.cpp src/slam_node_main.cpp src/state_writer.cpp)
target_link_libraries(mbot_slam mbot_slam_pipeline)
target_compile_options(mbot_slam PRIVATE -Wall -Wextra -Werror)
add_dependencies(mbot_slam ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})

# map_server's node and its map_saver command, on mbot_core's map_server format.
add_executable(map_server src/map_server_main.cpp)
target_link_libraries(map_server mbot_slam_pipeline)
target_compile_options(map_server PRIVATE -Wall -Wextra -Werror)
add_executable(map_saver src/map_saver_main.cpp)
target_link_libraries(map_saver mbot_slam_pipeline)
target_compile_options(map_saver PRIVATE -Wall -Wextra -Werror)

catkin_install_python(PROGRAMS scripts/waypoint_drive.py scripts/record_bags.py
                      scripts/carmen_to_bag.py scripts/eval_slam.py scripts/sweep_slam.py
                      scripts/slam_tum.py scripts/map_agreement.py
                      DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(mbot_slam_pipeline_test test/slam_pipeline_test.cpp test/map_conversion_test.cpp)
  target_link_libraries(mbot_slam_pipeline_test mbot_slam_pipeline gtest_main)
  target_compile_options(mbot_slam_pipeline_test PRIVATE -Wall -Wextra -Werror)
  target_compile_definitions(mbot_slam_pipeline_test PRIVATE
    MBOT_SLAM_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/../mbot_bringup/config/mbot_slam.yaml"
    MBOT_SLAM_BUILDING_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/../mbot_bringup/config/mbot_slam_building.yaml")
  find_package(rostest REQUIRED)
  # The rosbag tools (no roscore needed).
  add_rostest(test/carmen_to_bag.test)
  add_rostest(test/eval_slam.test)
  add_rostest(test/sweep_slam.test)
  add_rostest(test/map_agreement.test)
  # slam_offline on bags/: maze SLAM vs ground truth and world, localization, de-skew, bad input.
  add_rostest(test/slam_offline.test DEPENDENCIES slam_offline)
  # slam_offline --reference / --relations scores on self-made bags, and the end of a bag.
  add_rostest(test/slam_offline_score.test DEPENDENCIES slam_offline)
  # The node on the maze bag: topics, tf, tracking, reconfigure, services, /initialpose, bad
  # parameters.
  add_rostest(test/slam_node.test DEPENDENCIES mbot_slam)
  # The node with backend:=graph on the maze bag: /slam/graph markers with loop closures, the
  # back end's /map, static_map and save_map, the corrected pose, an /initialpose fold.
  add_rostest(test/slam_graph.test DEPENDENCIES mbot_slam)
  # The same on the raw MIT-CSAIL log at 8x: real loop closures at building scale (skipped
  # without ../shared/datasets; about 65 s).
  add_rostest(test/slam_graph_csail.test DEPENDENCIES mbot_slam)
  # A real log: Freiburg 079 with noisy odometry (skipped without ../shared/datasets).
  add_rostest(test/freiburg.test DEPENDENCIES slam_offline)
  # A raw real log at building scale: MIT-CSAIL with its own odometry, the pose-graph back end
  # against the corrected log (skipped without ../shared/datasets).
  add_rostest(test/csail_graph.test DEPENDENCIES slam_offline)
  # map_server and map_saver on the maze world: /map, /map_metadata, static_map, saved files
  # loading back in map_server and in localization mode, bad files and arguments.
  add_rostest(test/map_server.test DEPENDENCIES map_server map_saver mbot_slam)
  # The SLAM node's static_map and /map_metadata agree with /map (a short stretch of the maze
  # bag); map_saver on its map with --occ / --free.
  add_rostest(test/slam_static_map.test DEPENDENCIES map_saver mbot_slam)
endif()
install(TARGETS mbot_slam slam_offline map_server map_saver RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
