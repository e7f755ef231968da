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

add_compile_options(-Wall -Wextra)

option(SEQMATCHNET_BUILD_TESTS "Build the GoogleTest suite" ON)

add_subdirectory(seqmatchnet)
add_subdirectory(apps)
if(SEQMATCHNET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
include(cmake/install.cmake)
