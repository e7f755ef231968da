cmake_minimum_required(VERSION 3.18)
project(seqmatchnet VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# All dependencies come from Debian's archive (scripts/install-deps.sh installs them): the
# libraries' in cmake/dependencies.cmake, which the installed package config includes too.
include(cmake/dependencies.cmake)
find_package(CLI11 REQUIRED)  # the command line's parser (apps/ only)
# The ROS 1 node (`seqmatchnet ros`, seqmatchnet/ros/): roscpp, the geometry_msgs and sensor_msgs
# headers, and gencpp with std_msgs' definitions for the node's own message (seqmatchnet_msgs/Match).
# Optional: where any is missing the rest builds as before, and `seqmatchnet --version` and
# `seqmatchnet ros` say the node is not built. gencpp runs under Debian's own Python, whose
# dist-packages hold genmsg (a python3 earlier on PATH, e.g. a pyenv shim, may not).
option(SEQMATCHNET_ROS_NODE "Build the ROS 1 node where Debian's roscpp is found" ON)
set(SEQMATCHNET_HAVE_ROS_NODE OFF)
if(SEQMATCHNET_ROS_NODE)
  pkg_check_modules(ROSCPP IMPORTED_TARGET roscpp)
  find_path(GEOMETRY_MSGS_INCLUDE_DIR geometry_msgs/PoseWithCovarianceStamped.h)
  find_file(GENCPP_SCRIPT gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
  find_path(GENCPP_TEMPLATES msg.h.template PATHS /usr/share/gencpp NO_DEFAULT_PATH)
  find_path(STD_MSGS_MSG_DIR Header.msg PATHS /usr/share/std_msgs/msg NO_DEFAULT_PATH)
  find_program(ROS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(ROSCORE_EXECUTABLE roscore)
  set(ros_missing "")
  foreach(need ROSCPP_FOUND GEOMETRY_MSGS_INCLUDE_DIR GENCPP_SCRIPT GENCPP_TEMPLATES STD_MSGS_MSG_DIR ROS_PYTHON)
    if(NOT ${need})
      list(APPEND ros_missing ${need})
    endif()
  endforeach()
  if(ros_missing)
    message(STATUS "ROS node: not built (not found: ${ros_missing}; scripts/install-deps.sh installs libroscpp-dev, "
                   "libgeometry-msgs-dev, python3-gencpp and ros-std-msgs)")
  else()
    set(SEQMATCHNET_HAVE_ROS_NODE ON)
    message(STATUS "ROS node: built (roscpp ${ROSCPP_VERSION})")
  endif()
else()
  message(STATUS "ROS node: not built (SEQMATCHNET_ROS_NODE=OFF)")
endif()

add_compile_options(-Wall -Wextra)

option(SEQMATCHNET_BUILD_TESTS "Build the GoogleTest suite" ON)

add_subdirectory(seqmatchnet)
add_subdirectory(apps)
if(SEQMATCHNET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
include(cmake/install.cmake)
