file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
list(FILTER srcs EXCLUDE REGEX "_test\\.cc$")
add_executable(unshake ${srcs})
target_link_libraries(unshake PRIVATE unshake_video unshake_sim CLI11::CLI11)
# --version prints the project's version (project() in the top CMakeLists.txt).
target_compile_definitions(unshake PRIVATE UNSHAKE_VERSION="${PROJECT_VERSION}")
