file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
list(FILTER srcs EXCLUDE REGEX "_test\\.cc$")
add_executable(unshake ${srcs})
target_link_libraries(unshake PRIVATE unshake_util unshake_image unshake_sensor unshake_motion
                      unshake_kernel unshake_restore unshake_calib unshake_sim unshake_pipeline
                      unshake_video CLI11::CLI11)
# --version prints the project's version (project() in the top CMakeLists.txt).
target_compile_definitions(unshake PRIVATE UNSHAKE_VERSION="${PROJECT_VERSION}")
