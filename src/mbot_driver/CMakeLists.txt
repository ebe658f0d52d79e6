cmake_minimum_required(VERSION 3.10)
project(mbot_driver)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS roscpp geometry_msgs sensor_msgs diagnostic_msgs std_srvs
                                        mbot_msgs mbot_core mbot_ros_common)
find_package(Threads REQUIRED)
catkin_package()

# The wire protocol comes from the firmware's own sources: one definition for both ends.
include(${CMAKE_CURRENT_SOURCE_DIR}/../../firmware/core/mbot_fw_core.cmake)

add_library(mbot_driver_lib src/msg_conversion.cpp src/options.cpp
                            src/mbot_driver.cpp)
target_include_directories(mbot_driver_lib PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(mbot_driver_lib PUBLIC mbot_fw_core ${catkin_LIBRARIES} Threads::Threads)
target_compile_options(mbot_driver_lib PRIVATE -Wall -Wextra -Werror)
add_dependencies(mbot_driver_lib ${catkin_EXPORTED_TARGETS})

add_executable(mbot_driver src/mbot_driver_main.cpp)
target_link_libraries(mbot_driver mbot_driver_lib)
target_compile_options(mbot_driver PRIVATE -Wall -Wextra -Werror)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  catkin_add_gtest(mbot_driver_conversion_test test/msg_conversion_test.cpp)
  target_link_libraries(mbot_driver_conversion_test mbot_driver_lib gtest_main)
  add_rostest(test/driver.test)
  add_rostest(test/driver_sim_time.test)
  # Our own firmware core behind a pty, for the firmware-in-the-loop rostest.
  add_executable(firmware_pico test/firmware_pico.cpp)
  target_link_libraries(firmware_pico mbot_fw_core)
  target_compile_options(firmware_pico PRIVATE -Wall -Wextra -Werror)
  add_dependencies(tests firmware_pico)
  add_rostest(test/firmware.test DEPENDENCIES firmware_pico)
endif()

install(TARGETS mbot_driver RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY udev DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(PROGRAMS scripts/install_udev_rules.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
