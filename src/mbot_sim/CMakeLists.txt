cmake_minimum_required(VERSION 3.10)
project(mbot_sim)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS roscpp rosgraph_msgs sensor_msgs nav_msgs std_msgs std_srvs
                                        mbot_msgs mbot_core mbot_ros_common)
catkin_package()

# The firmware core, compiled from the firmware's own sources: the simulated Pico runs it.
include(${CMAKE_CURRENT_SOURCE_DIR}/../../firmware/core/mbot_fw_core.cmake)

# The simulated Pico (firmware core behind the pty), ROS-free so it is unit tested.
add_library(mbot_sim_link STATIC src/firmware_link.cpp src/pty_port.cpp)
target_include_directories(mbot_sim_link PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(mbot_sim_link PUBLIC mbot_fw_core ${catkin_LIBRARIES})
target_compile_options(mbot_sim_link PRIVATE -Wall -Wextra -Werror)
add_dependencies(mbot_sim_link ${catkin_EXPORTED_TARGETS})

add_executable(mbot_sim src/mbot_sim_main.cpp src/sim_node.cpp src/options.cpp)
target_include_directories(mbot_sim PRIVATE include ${catkin_INCLUDE_DIRS})
target_link_libraries(mbot_sim mbot_sim_link mbot_fw_core ${catkin_LIBRARIES})
target_compile_options(mbot_sim PRIVATE -Wall -Wextra -Werror)
add_dependencies(mbot_sim ${catkin_EXPORTED_TARGETS})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(mbot_sim_firmware_link_test test/firmware_link_test.cpp)
  target_link_libraries(mbot_sim_firmware_link_test mbot_sim_link gtest_main)
  target_compile_options(mbot_sim_firmware_link_test PRIVATE -Wall -Wextra -Werror)
  find_package(rostest REQUIRED)
  add_rostest(test/driver_kill.test DEPENDENCIES mbot_sim)
  add_rostest(test/worlds.test)
endif()

catkin_install_python(PROGRAMS scripts/measure_driver_kill.py
                      DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS mbot_sim RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY worlds DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
