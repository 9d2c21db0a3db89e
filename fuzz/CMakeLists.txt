# libFuzzer targets, one per reader and input kind (docs/reliability.md, "Fuzzing"); `make fuzz`
# builds and runs them (fuzz/run.sh), with corpora seeded by fuzz/seeds.py.
add_custom_target(fuzzers)

# unshake_add_fuzzer(NAME SOURCE LIBRARY [DEFINITIONS...])
function(unshake_add_fuzzer name source library)
  add_executable(fuzz_${name} ${source})
  target_include_directories(fuzz_${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_link_libraries(fuzz_${name} PRIVATE ${library})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${name} PRIVATE ${ARGN})
  add_dependencies(fuzzers fuzz_${name})
endfunction()

# Images: the format comes from the bytes; the four targets differ by corpus.
foreach(codec png jpeg tiff pnm)
  unshake_add_fuzzer(${codec} image_fuzzer.cc unshake_image)
endforeach()
unshake_add_fuzzer(photo_metadata photo_metadata_fuzzer.cc unshake_image
                   UNSHAKE_FUZZ_EXTENSION=".jpg")

# IMU logs, one target per format, and the detection that picks among them.
foreach(pair csv:kCsv android:kAndroid tsv:kNsTsv lai:kLai gcsv:kGcsv gpmf_payload:kGpmf
             gpmf_mp4:kGpmf orientation_log:kOrientation imu_auto:kAuto)
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 name)
  list(GET pair 1 format)
  unshake_add_fuzzer(${name} imu_log_fuzzer.cc unshake_sensor UNSHAKE_FUZZ_IMU_FORMAT=${format}
                     UNSHAKE_FUZZ_EXTENSION=".log")
endforeach()

unshake_add_fuzzer(camera_json camera_fuzzer.cc unshake_sensor)
unshake_add_fuzzer(lens_profile camera_fuzzer.cc unshake_sensor)
unshake_add_fuzzer(frame_times frame_times_fuzzer.cc unshake_sensor)
unshake_add_fuzzer(deepgyro deepgyro_fuzzer.cc unshake_sensor)
unshake_add_fuzzer(depth_grid depth_grid_fuzzer.cc unshake_motion)
unshake_add_fuzzer(kernel_csv kernel_fuzzer.cc unshake_kernel UNSHAKE_FUZZ_EXTENSION=".csv")
unshake_add_fuzzer(kernel_png kernel_fuzzer.cc unshake_kernel UNSHAKE_FUZZ_EXTENSION=".png")
unshake_add_fuzzer(kernel_field kernel_field_fuzzer.cc unshake_kernel)
unshake_add_fuzzer(flutter_txt flutter_codes_fuzzer.cc unshake_kernel UNSHAKE_FUZZ_EXTENSION=".txt")
unshake_add_fuzzer(flutter_json flutter_codes_fuzzer.cc unshake_kernel
                   UNSHAKE_FUZZ_EXTENSION=".json")
