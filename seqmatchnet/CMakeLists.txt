# Two libraries, so that code without LibTorch compiles in seconds:
#  - seqmatchnet_core: file formats, the route simulator, routes from a camera log, YAML reading,
#                      run folders, file hashes and build/host provenance (no LibTorch);
#  - seqmatchnet_lib:  everything on tensors (windows, matching, model, training, evaluation).
file(GLOB SEQMATCHNET_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/config/yaml_reader.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/data/io/npy.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/data/io/hdf5_file.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/data/io/text_matrix.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/data/io/matrix_io.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/data/simulator/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/data/release/db_struct.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/data/release/db_writer.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/data/release/release_layout.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/data/release/release_presets.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/data/images/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/data/route/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/plot/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/report/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/provenance/build_info.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/provenance/file_hasher.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/provenance/host_info.cc)
file(GLOB_RECURSE SEQMATCHNET_ALL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# ros/: the node's files need roscpp (seqmatchnet_ros below); its options (ros_node_options.cc) do not.
file(GLOB SEQMATCHNET_ROS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ros/*.cc)
list(REMOVE_ITEM SEQMATCHNET_ROS_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/ros/ros_node_options.cc)
set(SEQMATCHNET_TORCH_SOURCES ${SEQMATCHNET_ALL_SOURCES})
list(REMOVE_ITEM SEQMATCHNET_TORCH_SOURCES ${SEQMATCHNET_CORE_SOURCES} ${SEQMATCHNET_ROS_SOURCES})
# localize/ goes last, in unity batches of its own, so that the earlier folders' batches stay as
# they were (a folder sorted into the middle of the list would shift, and rebuild, all after it);
# the ROS node's options, for the same reason, after it.
file(GLOB SEQMATCHNET_LOCALIZE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/localize/*.cc)
set(SEQMATCHNET_ROS_OPTIONS_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/ros/ros_node_options.cc)
list(REMOVE_ITEM SEQMATCHNET_TORCH_SOURCES ${SEQMATCHNET_LOCALIZE_SOURCES} ${SEQMATCHNET_ROS_OPTIONS_SOURCE})
list(APPEND SEQMATCHNET_TORCH_SOURCES ${SEQMATCHNET_LOCALIZE_SOURCES} ${SEQMATCHNET_ROS_OPTIONS_SOURCE})

# The version and git commit baked into every binary (provenance/build_info.h). Re-stamped at
# every build; the header changes, and build_info.cc recompiles, only when the commit or the
# tree's state does.
set(SEQMATCHNET_STAMP ${CMAKE_CURRENT_BINARY_DIR}/generated/seqmatchnet/provenance/build_stamp.h)
add_custom_target(seqmatchnet_build_stamp ALL
  BYPRODUCTS ${SEQMATCHNET_STAMP}
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${SEQMATCHNET_STAMP}
          -DVERSION=${PROJECT_VERSION} -DBUILD_TYPE=${CMAKE_BUILD_TYPE} -P ${PROJECT_SOURCE_DIR}/cmake/build_stamp.cmake
  COMMENT "Stamping the git commit into build_stamp.h" VERBATIM)

add_library(seqmatchnet_core STATIC ${SEQMATCHNET_CORE_SOURCES})
add_dependencies(seqmatchnet_core seqmatchnet_build_stamp)
# Headers are included as "seqmatchnet/...": from the checkout here, from <prefix>/include installed
# (cmake/install.cmake). No installed header includes HDF5's.
target_include_directories(seqmatchnet_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                           "$<BUILD_INTERFACE:${HDF5_C_INCLUDE_DIRS}>" $<INSTALL_INTERFACE:include>)
target_include_directories(seqmatchnet_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(seqmatchnet_core
  PUBLIC Eigen3::Eigen yaml-cpp spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads seqmatchnet::hdf5
         PkgConfig::MATIO PkgConfig::PLPLOT OpenSSL::Crypto ZLIB::ZLIB seqmatchnet::opencv
         PkgConfig::GEOGRAPHICLIB PkgConfig::PUGIXML PkgConfig::EXIV2)
# Only data/route/ros_bag.cc includes the ROS headers (and Boost through them).
target_link_libraries(seqmatchnet_core PRIVATE seqmatchnet::rosbag)

add_library(seqmatchnet_lib STATIC ${SEQMATCHNET_TORCH_SOURCES})
target_link_libraries(seqmatchnet_lib PUBLIC seqmatchnet_core ${TORCH_LIBRARIES} faiss seqmatchnet::dnnl)
# <torch/torch.h> costs ~20 s per translation unit on 2 cores even from a precompiled header
# (the header image is ~570 MB): parse it once, and compile the tensor code as a few unity
# batches so the image is loaded a few times rather than once per file.
target_precompile_headers(seqmatchnet_lib PRIVATE <torch/torch.h>)
set_target_properties(seqmatchnet_lib PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
# c10d's and Gloo's headers are heavy: the one file that includes them is compiled on its own
# rather than make a whole unity batch pay for them (TorchConfig defines USE_C10D_GLOO, under
# which c10d declares ProcessGroupGloo). bench/allreduce_bench.cc is on its own as well, which
# keeps the other files' unity batches as they were (a file added early in the list would shift,
# and rebuild, them all). glog: its level is raised while a TCPStore connects (communicator.cc).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/distributed/communicator.cc
                            ${CMAKE_CURRENT_SOURCE_DIR}/bench/allreduce_bench.cc
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(seqmatchnet_lib PUBLIC glog)

# The ROS 1 node (ros/), where the top CMakeLists.txt found roscpp: a library of its own, so that
# roscpp's and Boost's headers reach only its few files, outside the unity batches. Its message,
# seqmatchnet_msgs/Match (ros/msg/Match.msg), is generated at build time by Debian's gencpp.
if(SEQMATCHNET_HAVE_ROS_NODE)
  set(ROS_MSG_DIR ${CMAKE_CURRENT_SOURCE_DIR}/ros/msg)
  set(ROS_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated-ros)
  add_custom_command(
    OUTPUT ${ROS_GENERATED}/seqmatchnet_msgs/Match.h
    COMMAND ${ROS_PYTHON} ${GENCPP_SCRIPT} ${ROS_MSG_DIR}/Match.msg -p seqmatchnet_msgs
            -Iseqmatchnet_msgs:${ROS_MSG_DIR} -Istd_msgs:${STD_MSGS_MSG_DIR} -o ${ROS_GENERATED}/seqmatchnet_msgs
            -e ${GENCPP_TEMPLATES}
    DEPENDS ${ROS_MSG_DIR}/Match.msg
    COMMENT "Generating seqmatchnet_msgs/Match.h (gencpp)" VERBATIM)
  add_library(seqmatchnet_ros STATIC ${SEQMATCHNET_ROS_SOURCES} ${ROS_GENERATED}/seqmatchnet_msgs/Match.h)
  target_include_directories(seqmatchnet_ros SYSTEM PUBLIC ${ROS_GENERATED})
  target_link_libraries(seqmatchnet_ros PUBLIC seqmatchnet_lib PkgConfig::ROSCPP)
endif()
