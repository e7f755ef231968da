# `cmake --install build --prefix P`: what a robot's own program needs to use seqmatchnet.
#   P/bin/seqmatchnet, P/bin/seqmatchnet-engine      the command line (the launcher runs the engine beside it)
#   P/include/seqmatchnet/**.h                       the library's headers, paths as in the checkout
#   P/lib/libseqmatchnet_lib.a, libseqmatchnet_core.a
#   P/lib/cmake/seqmatchnet/                         the package: find_package(seqmatchnet) gives
#       seqmatchnet::seqmatchnet (everything, LibTorch included) and seqmatchnet::core (file
#       formats, the simulator, YAML, provenance: no LibTorch), with their dependencies found again
#       through cmake/dependencies.cmake (docs/building.md, "Installing").
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(SEQMATCHNET_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/seqmatchnet)

install(TARGETS seqmatchnet seqmatchnet_engine RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set_target_properties(seqmatchnet_lib PROPERTIES EXPORT_NAME seqmatchnet)
set_target_properties(seqmatchnet_core PROPERTIES EXPORT_NAME core)
install(TARGETS seqmatchnet_lib seqmatchnet_core EXPORT seqmatchnet-targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/seqmatchnet/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/seqmatchnet
        FILES_MATCHING PATTERN "*.h")
install(EXPORT seqmatchnet-targets NAMESPACE seqmatchnet:: DESTINATION ${SEQMATCHNET_CMAKE_DIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/seqmatchnet-config.cmake.in
                              ${PROJECT_BINARY_DIR}/seqmatchnet-config.cmake INSTALL_DESTINATION ${SEQMATCHNET_CMAKE_DIR}
                              PATH_VARS CMAKE_INSTALL_BINDIR)
# 0.x: a minor version may change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/seqmatchnet-config-version.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/seqmatchnet-config.cmake ${PROJECT_BINARY_DIR}/seqmatchnet-config-version.cmake
              ${PROJECT_SOURCE_DIR}/cmake/dependencies.cmake
        DESTINATION ${SEQMATCHNET_CMAKE_DIR})
