cmake_minimum_required(VERSION 3.18)
project(seqmatchnet VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# All dependencies come from Debian's archive (scripts/install-deps.sh installs them).
find_package(Torch REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(OpenSSL REQUIRED)  # libcrypto's SHA-256 for checksums and input hashes (libssl-dev)
find_package(ZLIB REQUIRED)     # CRC-32 of the zip entries of .pt files before LibTorch parses them
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)  # faiss's exported target names OpenMP::OpenMP_CXX
find_package(faiss REQUIRED)   # shortlist mode (libfaiss-dev)
# oneDNN's matmul directly (libdnnl-dev: the headers of the libdnnl.so.2 LibTorch links): bf16
# operands with float32 results, and distances fused into the product (runtime/onednn_matmul.h).
# Found by hand: Debian's dnnl-config.cmake asks for OpenCL, which a CPU build does not use.
find_path(DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.hpp REQUIRED)
find_library(DNNL_LIBRARY dnnl REQUIRED)
add_library(seqmatchnet_dnnl INTERFACE)
target_link_libraries(seqmatchnet_dnnl INTERFACE ${DNNL_LIBRARY})
if(NOT DNNL_INCLUDE_DIR IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
  target_include_directories(seqmatchnet_dnnl SYSTEM INTERFACE ${DNNL_INCLUDE_DIR})
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)           # the authors' .db struct files
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot-c++ plplot)  # figures (plsabort is C only)
# Routes from a camera log (seqmatchnet/data/route/): latitude/longitude to UTM, GPX tracks, and
# the GPS positions in images' EXIF.
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib)
pkg_check_modules(PUGIXML REQUIRED IMPORTED_TARGET pugixml)
pkg_check_modules(EXIV2 REQUIRED IMPORTED_TARGET exiv2)
# ROS 1 bags (rosbag_storage and the sensor_msgs headers). Debian lays pluginlib, class_loader, ament_index_cpp,
# rcpputils and rcutils out ROS 2 style (/usr/include/<pkg>/<pkg>/...), which rosbag/bag.h
# includes as <pkg/...>, and rosbag_storage.pc requires a pluginlib.pc Debian does not ship:
# the folders and libraries are found one by one instead.
find_path(ROSBAG_INCLUDE_DIR rosbag/bag.h REQUIRED)
find_path(SENSOR_MSGS_INCLUDE_DIR sensor_msgs/NavSatFix.h REQUIRED)
add_library(seqmatchnet_rosbag INTERFACE)
foreach(dir ${ROSBAG_INCLUDE_DIR} ${SENSOR_MSGS_INCLUDE_DIR})
  # /usr/include itself must not be named: a -isystem /usr/include breaks libstdc++'s #include_next.
  if(NOT dir IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
    target_include_directories(seqmatchnet_rosbag SYSTEM INTERFACE ${dir})
  endif()
endforeach()
foreach(package pluginlib class_loader rcpputils rcutils ament_index_cpp)
  find_path(ROSBAG_${package}_INCLUDE_DIR ${package} PATHS /usr/include/${package} NO_DEFAULT_PATH REQUIRED)
  target_include_directories(seqmatchnet_rosbag SYSTEM INTERFACE ${ROSBAG_${package}_INCLUDE_DIR})
endforeach()
foreach(library rosbag_storage roscpp_serialization rostime cpp_common console_bridge)
  find_library(ROSBAG_${library}_LIBRARY ${library} REQUIRED)
  target_link_libraries(seqmatchnet_rosbag INTERFACE ${ROSBAG_${library}_LIBRARY})
endforeach()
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
# Images and videos in (describe): OpenCV's core, imgproc, imgcodecs and videoio modules alone.
# Debian ships OpenCVConfig.cmake only in libopencv-dev, which pulls in every module (VTK and MPI
# among their needs); the four modules' -dev packages have headers and libraries but no config.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
add_library(seqmatchnet_opencv INTERFACE)
target_include_directories(seqmatchnet_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
foreach(module core imgproc imgcodecs videoio)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  target_link_libraries(seqmatchnet_opencv INTERFACE ${OPENCV_${module}_LIBRARY})
endforeach()

add_compile_options(-Wall -Wextra)

option(SEQMATCHNET_BUILD_TESTS "Build the GoogleTest suite" ON)

add_subdirectory(seqmatchnet)
add_subdirectory(apps)
if(SEQMATCHNET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
