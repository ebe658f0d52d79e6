# Standalone (catkin-free) build of the ROS-free mbot_core library, its GoogleTest suite and the
# portable firmware core, for cross-compiling to the Raspberry Pi 4 (aarch64). Used by
# src/mbot_bringup/scripts/check_aarch64.sh:
#   cmake -S src/mbot_core/cross -B build_aarch64 \
#     -DCMAKE_TOOLCHAIN_FILE=src/mbot_core/cross/aarch64-linux-gnu.cmake
# Same sources and warning flags as the catkin build (src/mbot_core/CMakeLists.txt) and the
# firmware build (firmware/core/mbot_fw_core.cmake). GoogleTest is compiled from Debian's source
# package (googletest, /usr/src/googletest) with the cross compiler, so no arm64 libraries are
# needed; Eigen is header-only and taken from the host's /usr/include/eigen3.
cmake_minimum_required(VERSION 3.13)
project(mbot_core_cross C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# The host build's optimisation (the top-level Makefile's RelWithDebInfo: -O2, NDEBUG), whose
# warnings (e.g. maybe-uninitialized) depend on it, without the debug info: a faster build.
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

get_filename_component(MBOT_CORE_DIR ${CMAKE_CURRENT_LIST_DIR}/.. ABSOLUTE)
get_filename_component(MBOT_TOP_DIR ${CMAKE_CURRENT_LIST_DIR}/../../.. ABSOLUTE)

# Eigen: header-only; found outside the cross tree, so by path rather than find_package.
find_path(EIGEN3_INCLUDE_DIR Eigen/Core PATHS /usr/include/eigen3 NO_DEFAULT_PATH
          NO_CMAKE_FIND_ROOT_PATH)
if(NOT EIGEN3_INCLUDE_DIR)
  message(FATAL_ERROR
          "Eigen headers not found in /usr/include/eigen3 (apt-get install libeigen3-dev)")
endif()

# GoogleTest from source (Debian package googletest).
set(GTEST_SOURCE_DIR /usr/src/googletest CACHE PATH "GoogleTest source tree")
if(NOT EXISTS ${GTEST_SOURCE_DIR}/googletest/CMakeLists.txt)
  message(FATAL_ERROR
          "GoogleTest sources not found in ${GTEST_SOURCE_DIR} (apt-get install googletest)")
endif()
set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
add_subdirectory(${GTEST_SOURCE_DIR}/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)

# The library, as in src/mbot_core/CMakeLists.txt.
file(GLOB_RECURSE MBOT_CORE_SOURCES CONFIGURE_DEPENDS ${MBOT_CORE_DIR}/src/*.cpp)
# The pose-graph back end (src/slam/pose_graph*.cpp, the catkin build's mbot_core_graph) needs
# Ceres, which has no arm64 build here: left out, with its tests.
list(FILTER MBOT_CORE_SOURCES EXCLUDE REGEX ".*/src/slam/pose_graph[^/]*\\.cpp$")
add_library(mbot_core STATIC ${MBOT_CORE_SOURCES})
target_include_directories(mbot_core PUBLIC ${MBOT_CORE_DIR}/include)
target_include_directories(mbot_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})
target_compile_options(mbot_core PRIVATE -Wall -Wextra -Werror)

# Its unit tests: one executable, as catkin's mbot_core_test.
file(GLOB MBOT_CORE_TESTS CONFIGURE_DEPENDS ${MBOT_CORE_DIR}/test/*_test.cpp)
list(FILTER MBOT_CORE_TESTS EXCLUDE REGEX ".*/test/pose_graph[^/]*_test\\.cpp$")
add_executable(mbot_core_test ${MBOT_CORE_TESTS})
target_link_libraries(mbot_core_test mbot_core gtest_main)
target_compile_options(mbot_core_test PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(mbot_core_test PRIVATE MBOT_CORE_SOURCE_DIR="${MBOT_CORE_DIR}")

# The portable firmware core (C), the same target definition as the firmware and catkin builds.
include(${MBOT_TOP_DIR}/firmware/core/mbot_fw_core.cmake)

# Times logLikelihood() on the vector path against the scalar loop (check_aarch64.sh runs it
# under qemu); never a test.
add_executable(likelihood_paths likelihood_paths.cpp)
target_link_libraries(likelihood_paths mbot_core)
target_compile_options(likelihood_paths PRIVATE -Wall -Wextra -Werror)
