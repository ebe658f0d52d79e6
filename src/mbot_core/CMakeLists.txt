cmake_minimum_required(VERSION 3.10)
project(mbot_core)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED)
find_package(Eigen3 REQUIRED)
# The pose-graph back end (slam/pose_graph*.cpp) needs Ceres; it builds into its own library,
# mbot_core_graph, so mbot_core itself stays Eigen-only (the aarch64 cross check builds it
# without Ceres by leaving out src/slam/pose_graph*.cpp).
find_package(Ceres REQUIRED)

catkin_package(INCLUDE_DIRS include LIBRARIES mbot_core mbot_core_graph DEPENDS EIGEN3)

set(MBOT_CORE_GRAPH_REGEX ".*/src/slam/pose_graph[^/]*\\.cpp$")
file(GLOB_RECURSE MBOT_CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
set(MBOT_CORE_GRAPH_SOURCES ${MBOT_CORE_SOURCES})
list(FILTER MBOT_CORE_SOURCES EXCLUDE REGEX ${MBOT_CORE_GRAPH_REGEX})
list(FILTER MBOT_CORE_GRAPH_SOURCES INCLUDE REGEX ${MBOT_CORE_GRAPH_REGEX})
add_library(mbot_core ${MBOT_CORE_SOURCES})
target_include_directories(mbot_core PUBLIC include ${EIGEN3_INCLUDE_DIRS})
target_compile_options(mbot_core PRIVATE -Wall -Wextra -Werror)

add_library(mbot_core_graph ${MBOT_CORE_GRAPH_SOURCES})
target_link_libraries(mbot_core_graph PUBLIC mbot_core Ceres::ceres)
target_compile_options(mbot_core_graph PRIVATE -Wall -Wextra -Werror)

if(CATKIN_ENABLE_TESTING)
  set(MBOT_CORE_GRAPH_TEST_REGEX ".*/test/pose_graph[^/]*_test\\.cpp$")
  file(GLOB MBOT_CORE_TESTS CONFIGURE_DEPENDS test/*_test.cpp)
  set(MBOT_CORE_GRAPH_TESTS ${MBOT_CORE_TESTS})
  list(FILTER MBOT_CORE_TESTS EXCLUDE REGEX ${MBOT_CORE_GRAPH_TEST_REGEX})
  list(FILTER MBOT_CORE_GRAPH_TESTS INCLUDE REGEX ${MBOT_CORE_GRAPH_TEST_REGEX})
  catkin_add_gtest(mbot_core_test ${MBOT_CORE_TESTS})
  target_link_libraries(mbot_core_test mbot_core gtest_main)
  target_compile_options(mbot_core_test PRIVATE -Wall -Wextra -Werror)
  # layering_test.cpp reads the library's own sources to check the layers of its folders.
  target_compile_definitions(mbot_core_test PRIVATE MBOT_CORE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  # The pose-graph tests (test/pose_graph*_test.cpp) need mbot_core_graph, hence Ceres.
  catkin_add_gtest(mbot_core_graph_test ${MBOT_CORE_GRAPH_TESTS})
  target_link_libraries(mbot_core_graph_test mbot_core_graph gtest_main)
  target_compile_options(mbot_core_graph_test PRIVATE -Wall -Wextra -Werror)
endif()

# Benchmarks (Google Benchmark): built when the library is found, never run as tests.
find_package(benchmark QUIET)
file(GLOB MBOT_CORE_BENCHMARKS CONFIGURE_DEPENDS bench/*_bench.cpp)
if(benchmark_FOUND AND MBOT_CORE_BENCHMARKS)
  foreach(bench_src ${MBOT_CORE_BENCHMARKS})
    get_filename_component(bench_name ${bench_src} NAME_WE)
    add_executable(${bench_name} ${bench_src})
    target_link_libraries(${bench_name} mbot_core benchmark::benchmark)
  endforeach()
endif()

# Command-line tools (one executable per tools/*.cpp, e.g. movingai_runner, planner_grids):
# built with the library into devel/lib/mbot_core/, never run as tests.
file(GLOB MBOT_CORE_TOOLS CONFIGURE_DEPENDS tools/*.cpp)
foreach(tool_src ${MBOT_CORE_TOOLS})
  get_filename_component(tool_name ${tool_src} NAME_WE)
  add_executable(${tool_name} ${tool_src})
  if(tool_name MATCHES "^pose_graph")
    target_link_libraries(${tool_name} mbot_core_graph)  # tools/pose_graph*.cpp need Ceres
  else()
    target_link_libraries(${tool_name} mbot_core)
  endif()
  target_compile_options(${tool_name} PRIVATE -Wall -Wextra -Werror)
endforeach()

# drive_sim runs the firmware core in the loop, as mbot_sim does (the same sources).
include(${CMAKE_CURRENT_SOURCE_DIR}/../../firmware/core/mbot_fw_core.cmake)
target_link_libraries(drive_sim mbot_fw_core)

install(TARGETS mbot_core mbot_core_graph ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/mbot_core/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION}/mbot_core)
