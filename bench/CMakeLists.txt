# Each bench/*_bench.cc is one Google Benchmark program.
file(GLOB benches CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc")
foreach(src ${benches})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE unshake_calib unshake_pipeline unshake_video unshake_sim benchmark::benchmark opencv_imgcodecs opencv_ml opencv_photo)
  target_compile_definitions(${name} PRIVATE UNSHAKE_DATA_DIR="${UNSHAKE_DATA_DIR}"
                             UNSHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
