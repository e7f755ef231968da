# seqmatchnet-engine: the program proper (LibTorch). seqmatchnet: a tiny launcher that sets
# OMP_WAIT_POLICY before the engine (and with it libgomp) is loaded; launcher/launcher.cc says why.
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(seqmatchnet_engine ${APP_SOURCES})
set_target_properties(seqmatchnet_engine PROPERTIES OUTPUT_NAME seqmatchnet-engine)
target_link_libraries(seqmatchnet_engine PRIVATE seqmatchnet_lib CLI11::CLI11)
target_precompile_headers(seqmatchnet_engine REUSE_FROM seqmatchnet_lib)
set_target_properties(seqmatchnet_engine PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
# `seqmatchnet ros` and `--version` say whether this build has the ROS node (cmd_ros.cc).
if(SEQMATCHNET_HAVE_ROS_NODE)
  target_link_libraries(seqmatchnet_engine PRIVATE seqmatchnet_ros)
  target_compile_definitions(seqmatchnet_engine PRIVATE SEQMATCHNET_ROS_NODE_ROSCPP="${ROSCPP_VERSION}")
elseif(NOT SEQMATCHNET_ROS_NODE)
  target_compile_definitions(seqmatchnet_engine PRIVATE SEQMATCHNET_ROS_NODE_OFF)
endif()

add_executable(seqmatchnet launcher/launcher.cc)
add_dependencies(seqmatchnet seqmatchnet_engine)

