# End-to-end tests: real data from ../shared/data, and the command-line tool itself.
file(GLOB tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc")
add_executable(unshake_e2e_test ${tests})
target_link_libraries(unshake_e2e_test PRIVATE unshake_image unshake_sensor unshake_motion unshake_sim
                      unshake_pipeline unshake_video unshake_testing GTest::gtest_main)
target_compile_definitions(unshake_e2e_test PRIVATE UNSHAKE_BINARY="$<TARGET_FILE:unshake>")
add_dependencies(unshake_e2e_test unshake)
gtest_discover_tests(unshake_e2e_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "UNSHAKE_DATA_DEFAULT=${UNSHAKE_DATA_DIR}")
target_compile_definitions(unshake_e2e_test PRIVATE UNSHAKE_VERSION="${PROJECT_VERSION}")

# The CMake dependencies equal the include graph, in docs/architecture.md's layer order.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layer_check
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/layer_check.py ${PROJECT_SOURCE_DIR})

# Every function over ~80 lines has its reason in docs/architecture.md ("Long functions").
add_test(NAME long_functions
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/long_functions.py --check
                 ${PROJECT_SOURCE_DIR}/src)

# The shared data folder: skipped (loudly) when it is missing, failed if UNSHAKE_DATA_REQUIRED=1.
add_test(NAME data_folder COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/data_folder.sh)
set_tests_properties(data_folder PROPERTIES SKIP_RETURN_CODE 77
                     ENVIRONMENT "UNSHAKE_DATA_DEFAULT=${UNSHAKE_DATA_DIR}")
