# The libraries seqmatchnet's libraries link, and the imported targets that wrap those found by
# hand (seqmatchnet::hdf5, ::opencv, ::dnnl, ::rosbag). Included by this project's build and,
# installed beside it, by seqmatchnet-config.cmake, so that a program linking the installed
# static libraries (find_package(seqmatchnet)) finds exactly what they were built with. Packages
# are required in the build; in the package config they go through find_dependency, which makes
# find_package(seqmatchnet) fail with the name of what is missing. All of it comes from Debian's
# archive (scripts/install-deps.sh installs it).
if(SEQMATCHNET_PACKAGE_CONFIG)
  include(CMakeFindDependencyMacro)
endif()
macro(seqmatchnet_dependency)
  if(SEQMATCHNET_PACKAGE_CONFIG)
    find_dependency(${ARGV})
  else()
    find_package(${ARGV} REQUIRED)
  endif()
endmacro()

seqmatchnet_dependency(Torch)
seqmatchnet_dependency(Eigen3 NO_MODULE)
seqmatchnet_dependency(HDF5 COMPONENTS C)
seqmatchnet_dependency(yaml-cpp)
seqmatchnet_dependency(spdlog)
seqmatchnet_dependency(nlohmann_json)
seqmatchnet_dependency(OpenSSL)  # libcrypto's SHA-256 for checksums and input hashes (libssl-dev)
seqmatchnet_dependency(ZLIB)     # CRC-32 of the zip entries of .pt files before LibTorch parses them
seqmatchnet_dependency(Threads)
seqmatchnet_dependency(OpenMP)   # faiss's exported target names OpenMP::OpenMP_CXX
seqmatchnet_dependency(faiss)    # shortlist mode (libfaiss-dev)
seqmatchnet_dependency(PkgConfig)

# FindHDF5 gives variables; the target carries its libraries into the installed package's
# interface (its headers are only the library's own .cc files', seqmatchnet/CMakeLists.txt).
if(NOT TARGET seqmatchnet::hdf5)
  add_library(seqmatchnet::hdf5 INTERFACE IMPORTED)
  target_link_libraries(seqmatchnet::hdf5 INTERFACE ${HDF5_C_LIBRARIES})
endif()

# oneDNN's matmul directly (libdnnl-dev: the headers of the libdnnl.so.2 LibTorch links): bf16
# operands with float32 results, and distances fused into the product (runtime/onednn_matmul.h).
# Found by hand: Debian's dnnl-config.cmake asks for OpenCL, which a CPU build does not use.
find_path(DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.hpp REQUIRED)
find_library(DNNL_LIBRARY dnnl REQUIRED)
if(NOT TARGET seqmatchnet::dnnl)
  add_library(seqmatchnet::dnnl INTERFACE IMPORTED)
  target_link_libraries(seqmatchnet::dnnl INTERFACE ${DNNL_LIBRARY})
  if(NOT DNNL_INCLUDE_DIR IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
    target_include_directories(seqmatchnet::dnnl SYSTEM INTERFACE ${DNNL_INCLUDE_DIR})
  endif()
endif()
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
foreach(package pluginlib class_loader rcpputils rcutils ament_index_cpp)
  find_path(ROSBAG_${package}_INCLUDE_DIR ${package} PATHS /usr/include/${package} NO_DEFAULT_PATH REQUIRED)
endforeach()
foreach(library rosbag_storage roscpp_serialization rostime cpp_common console_bridge)
  find_library(ROSBAG_${library}_LIBRARY ${library} REQUIRED)
endforeach()
if(NOT TARGET seqmatchnet::rosbag)
  add_library(seqmatchnet::rosbag INTERFACE IMPORTED)
  foreach(dir ${ROSBAG_INCLUDE_DIR} ${SENSOR_MSGS_INCLUDE_DIR})
    # /usr/include itself must not be named: a -isystem /usr/include breaks libstdc++'s #include_next.
    if(NOT dir IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
      target_include_directories(seqmatchnet::rosbag SYSTEM INTERFACE ${dir})
    endif()
  endforeach()
  foreach(package pluginlib class_loader rcpputils rcutils ament_index_cpp)
    target_include_directories(seqmatchnet::rosbag SYSTEM INTERFACE ${ROSBAG_${package}_INCLUDE_DIR})
  endforeach()
  foreach(library rosbag_storage roscpp_serialization rostime cpp_common console_bridge)
    target_link_libraries(seqmatchnet::rosbag INTERFACE ${ROSBAG_${library}_LIBRARY})
  endforeach()
endif()
# Images and videos in (describe): OpenCV's core, imgproc, imgcodecs and videoio modules alone.
# Debian ships OpenCVConfig.cmake only in libopencv-dev, which pulls in every module (VTK and MPI
# among their needs); the four modules' -dev packages have headers and libraries but no config.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs videoio)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
endforeach()
if(NOT TARGET seqmatchnet::opencv)
  add_library(seqmatchnet::opencv INTERFACE IMPORTED)
  target_include_directories(seqmatchnet::opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
  foreach(module core imgproc imgcodecs videoio)
    target_link_libraries(seqmatchnet::opencv INTERFACE ${OPENCV_${module}_LIBRARY})
  endforeach()
endif()
