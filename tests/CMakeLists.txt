find_package(GTest REQUIRED)
include(GoogleTest)

# Tests of the code without LibTorch (file formats, simulator, YAML, camera logs): quick to build.
# The folders mirror the library's; the two data tests on tensors are the torch suite's.
file(GLOB CORE_TEST_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/common/*_test.cc ${CMAKE_CURRENT_SOURCE_DIR}/config/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/provenance/*_test.cc ${CMAKE_CURRENT_SOURCE_DIR}/plot/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/report/*_test.cc ${CMAKE_CURRENT_SOURCE_DIR}/data/io/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/data/images/*_test.cc ${CMAKE_CURRENT_SOURCE_DIR}/data/release/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/data/route/*_test.cc ${CMAKE_CURRENT_SOURCE_DIR}/data/simulator/*_test.cc)
list(REMOVE_ITEM CORE_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/data/io/tensor_io_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/data/release/release_dataset_test.cc)
add_executable(seqmatchnet_core_tests ${CORE_TEST_SOURCES})
target_link_libraries(seqmatchnet_core_tests PRIVATE seqmatchnet_core GTest::gtest GTest::gtest_main
                      seqmatchnet::rosbag)  # the ROS bag tests write their bags
# Tests of the authors' data release read ../shared beside the checkout (and skip without it).
target_compile_definitions(seqmatchnet_core_tests PRIVATE SEQMATCHNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SEQMATCHNET_PROJECT_VERSION="${PROJECT_VERSION}")
gtest_discover_tests(seqmatchnet_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Everything on tensors, and the command line end to end.
file(GLOB_RECURSE ALL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
file(GLOB ROS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ros/*_test.cc)
set(TORCH_TEST_SOURCES ${ALL_TEST_SOURCES})
list(REMOVE_ITEM TORCH_TEST_SOURCES ${CORE_TEST_SOURCES} ${ROS_TEST_SOURCES})
add_executable(seqmatchnet_tests ${TORCH_TEST_SOURCES})
target_link_libraries(seqmatchnet_tests PRIVATE seqmatchnet_lib GTest::gtest GTest::gtest_main)
target_precompile_headers(seqmatchnet_tests REUSE_FROM seqmatchnet_lib)
set_target_properties(seqmatchnet_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
target_compile_definitions(seqmatchnet_tests PRIVATE
  SEQMATCHNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SEQMATCHNET_PROJECT_VERSION="${PROJECT_VERSION}"
  SEQMATCHNET_BINARY="$<TARGET_FILE:seqmatchnet>")
add_dependencies(seqmatchnet_tests seqmatchnet)
# The one file that writes ROS bags gets their headers (and Boost's) alone, outside the unity
# batches, so that the other files' compile lines stay as they are.
set(ROS_BAG_CLI_TEST ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_dataset_bag_test.cc)
get_target_property(ROS_BAG_INCLUDE_DIRS seqmatchnet::rosbag INTERFACE_INCLUDE_DIRECTORIES)
get_target_property(ROS_BAG_LIBRARIES seqmatchnet::rosbag INTERFACE_LINK_LIBRARIES)
set_source_files_properties(${ROS_BAG_CLI_TEST} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON
                            INCLUDE_DIRECTORIES "${ROS_BAG_INCLUDE_DIRS}")
target_link_libraries(seqmatchnet_tests PRIVATE ${ROS_BAG_LIBRARIES})
gtest_discover_tests(seqmatchnet_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900)

# The ROS node's tests (tests/ros/): its messages, and the node against a real master of its own
# (roscore on 127.0.0.1) with frames played by rosbag play, listened to by the small program a
# robot's own node would be (match_listener.cc). Only where the node is built; elsewhere one test
# says why they are skipped.
if(SEQMATCHNET_HAVE_ROS_NODE)
  add_executable(seqmatchnet_ros_listener ros/match_listener.cc)
  target_link_libraries(seqmatchnet_ros_listener PRIVATE seqmatchnet_ros)
  add_executable(seqmatchnet_ros_tests ${ROS_TEST_SOURCES})
  target_link_libraries(seqmatchnet_ros_tests PRIVATE seqmatchnet_ros seqmatchnet::rosbag GTest::gtest GTest::gtest_main)
  target_compile_definitions(seqmatchnet_ros_tests PRIVATE
    SEQMATCHNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SEQMATCHNET_BINARY="$<TARGET_FILE:seqmatchnet>"
    SEQMATCHNET_ROS_LISTENER="$<TARGET_FILE:seqmatchnet_ros_listener>")
  add_dependencies(seqmatchnet_ros_tests seqmatchnet seqmatchnet_ros_listener)
  gtest_discover_tests(seqmatchnet_ros_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
else()
  add_test(NAME Ros.SkippedWithoutTheNode
           COMMAND sh -c "echo 'the ROS node is not built (-DSEQMATCHNET_ROS_NODE=OFF, or roscpp, geometry_msgs, gencpp or std_msgs definitions not found when configured): its tests are skipped'; exit 77")
  set_tests_properties(Ros.SkippedWithoutTheNode PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The library's folders include only downwards (docs/architecture.md, Layout): a plain script, no build needed.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Layers.NoUpwardOrSidewaysIncludes
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME Layers.CheckerFindsPlantedIncludes
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-layers.py --self-test)

# The README's first command, twice in a row: the second run must succeed too (it replaces the
# demo's own run). In a folder of its own, so that a user's runs/demo is left alone.
add_test(NAME Demo.RunsTwiceInARow
         COMMAND bash -c "set -e; out=$(mktemp -d); trap 'rm -rf $out' EXIT; for i in 1 2; do SEQMATCHNET_DEMO_OUT=$out/demo bash scripts/demo.sh; test -s $out/demo/report.html; done"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# RUN_SERIAL: the script builds first (a no-op on a built tree), and a relink must not pull the
# binaries from under tests running beside it.
set_tests_properties(Demo.RunsTwiceInARow PROPERTIES ENVIRONMENT "SEQMATCHNET_BUILD_DIR=${CMAKE_BINARY_DIR}" TIMEOUT 900
                     RUN_SERIAL TRUE)

# `cmake --install` gives a `seqmatchnet` that runs from anywhere (the README's set-up): both
# programs installed into a temporary prefix, the launcher started from there finds its engine.
add_test(NAME Install.InstalledProgramRunsFromItsPrefix
         COMMAND bash -c "set -e; p=$(mktemp -d); trap 'rm -rf $p' EXIT; cmake --install ${CMAKE_BINARY_DIR} --prefix $p > /dev/null; cd /; $p/bin/seqmatchnet --version | grep -q '^seqmatchnet '")

# The README's tour runs as written (tests/readme/run_tour.sh): its ```sh blocks in order, from
# the repository root, on the Nordland frames of data/ (nothing beside the checkout). It builds
# (scripts/demo.sh) and trains, so it runs alone; so do image-models.md's commands, which train
# the CNN one epoch.
add_test(NAME Readme.TourRunsAsWritten COMMAND bash ${PROJECT_SOURCE_DIR}/tests/readme/run_tour.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(Readme.TourRunsAsWritten PROPERTIES TIMEOUT 1200 RUN_SERIAL TRUE)
add_test(NAME Docs.ImageModelsCommandsRunAsWritten
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/readme/run_tour.sh ${PROJECT_SOURCE_DIR} docs/image-models.md)
set_tests_properties(Docs.ImageModelsCommandsRunAsWritten PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
# robot.md's "Try it on the repository's frames": drives, a calibrated map and localize on the
# Nordland frames, as written (a few seconds).
add_test(NAME Docs.RobotCommandsRunAsWritten
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/readme/run_tour.sh ${PROJECT_SOURCE_DIR} docs/robot.md)
set_tests_properties(Docs.RobotCommandsRunAsWritten PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
add_test(NAME Readme.TourExtractorFindsPlantedCommands COMMAND bash ${PROJECT_SOURCE_DIR}/tests/readme/run_tour.sh --self-test)
add_test(NAME Docs.BuildingListsTheInstalledPackages
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/readme/check-packages.sh ${PROJECT_SOURCE_DIR})
add_test(NAME Readme.RelativeLinksPointAtFiles
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/readme/run_tour.sh --check-links ${PROJECT_SOURCE_DIR})

# `cmake --install` and the installed package: examples/localize_map built against a temporary
# prefix alone (tests/examples/run_installed_example.sh), localising as `localize` does.
add_test(NAME Examples.LocalizeMapBuildsAgainstTheInstalledPackage
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/examples/run_installed_example.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR} ${CMAKE_COMMAND} ${CMAKE_GENERATOR})
set_tests_properties(Examples.LocalizeMapBuildsAgainstTheInstalledPackage PROPERTIES TIMEOUT 900)
