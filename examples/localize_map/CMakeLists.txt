# A robot's own program using the installed seqmatchnet, not its source tree:
#   cmake -S examples/localize_map -B build-example -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-example
cmake_minimum_required(VERSION 3.18)
project(localize_map LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(seqmatchnet REQUIRED)

add_executable(localize_map localize_map.cc)
target_link_libraries(localize_map PRIVATE seqmatchnet::seqmatchnet)
