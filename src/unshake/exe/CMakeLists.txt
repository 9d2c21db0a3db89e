file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
list(FILTER srcs EXCLUDE REGEX "_test\\.cc$")
add_executable(unshake ${srcs})
target_link_libraries(unshake PRIVATE unshake_video unshake_sim CLI11::CLI11)
