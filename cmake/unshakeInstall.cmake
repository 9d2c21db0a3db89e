# The installed package (docs/library.md): the stage libraries, their public headers, the
# unshake::unshake target for find_package(unshake), a version file, and unshake.pc.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Every stage, in link order (each uses only the ones after it).
set(UNSHAKE_STAGES video pipeline sim faces guard calib restore kernel motion sensor image util)

add_library(unshake_library INTERFACE)
set_target_properties(unshake_library PROPERTIES EXPORT_NAME unshake)
foreach(stage ${UNSHAKE_STAGES})
  target_link_libraries(unshake_library INTERFACE unshake_${stage})
endforeach()
target_compile_features(unshake_library INTERFACE cxx_std_20)
add_library(unshake::unshake ALIAS unshake_library)

list(TRANSFORM UNSHAKE_STAGES PREPEND unshake_ OUTPUT_VARIABLE stage_targets)
install(TARGETS ${stage_targets} unshake_library EXPORT unshakeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/unshake/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/unshake
        FILES_MATCHING PATTERN "*.h"
        PATTERN "testing" EXCLUDE PATTERN "exe" EXCLUDE PATTERN "python" EXCLUDE)

set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/unshake)
install(EXPORT unshakeTargets NAMESPACE unshake:: DESTINATION ${config_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/unshakeConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/unshakeConfig.cmake INSTALL_DESTINATION ${config_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/unshakeConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/unshakeConfig.cmake ${PROJECT_BINARY_DIR}/unshakeConfigVersion.cmake
        DESTINATION ${config_dir})

# pkg-config: static stage libraries, so every dependency is in Libs, not Libs.private.
list(TRANSFORM UNSHAKE_STAGES PREPEND -lunshake_ OUTPUT_VARIABLE UNSHAKE_PC_LIBS)
list(JOIN UNSHAKE_PC_LIBS " " UNSHAKE_PC_LIBS)
file(RELATIVE_PATH UNSHAKE_PC_TO_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
configure_file(${PROJECT_SOURCE_DIR}/cmake/unshake.pc.in ${PROJECT_BINARY_DIR}/unshake.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/unshake.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(UNSHAKE_BUILD_TESTS)  # docs/library.md's example, built against a fresh install
  add_test(NAME install_consumer
           COMMAND ${PROJECT_SOURCE_DIR}/tests/install/consumer_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:unshake>)
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 600)
endif()
