# Photo metadata (EXIF, XMP, ICC) through Exiv2 (photo_metadata.h).
pkg_check_modules(EXIV2 REQUIRED IMPORTED_TARGET exiv2)
# The codecs directly (codecs.cc), not opencv_imgcodecs: its ~140 shared libraries cost every
# CLI call ~0.15 s of start-up. Tests and benchmarks that call cv::imread link it themselves.
unshake_add_stage(image DEPS unshake_util opencv_core opencv_imgproc PNG::PNG JPEG::JPEG TIFF::TIFF
                  PkgConfig::LIBDEFLATE PkgConfig::EXIV2
                  PkgConfig::FFTW3F ${FFTW3F_OMP_LIBRARY} TEST_DEPS opencv_imgcodecs)
# FFTW plans measured at build time for the restoration's window sizes (fft_wisdom_shapes.h;
# about a minute); off, the library plans every size with FFTW_ESTIMATE.
option(UNSHAKE_FFT_WISDOM "Measure FFTW plans for the common FFT sizes at build time" ON)
set(wisdom_source "${CMAKE_CURRENT_BINARY_DIR}/fft_wisdom_data.cc")
if(UNSHAKE_FFT_WISDOM)
  add_executable(unshake_fft_wisdom "${PROJECT_SOURCE_DIR}/tools/fft_wisdom.cc")
  target_include_directories(unshake_fft_wisdom PRIVATE "${PROJECT_SOURCE_DIR}/src")
  target_link_libraries(unshake_fft_wisdom PRIVATE PkgConfig::FFTW3F ${FFTW3F_OMP_LIBRARY})
  add_custom_command(OUTPUT "${wisdom_source}"
                     COMMAND unshake_fft_wisdom "${wisdom_source}"
                     DEPENDS unshake_fft_wisdom
                     COMMENT "Measuring FFTW plans for the common FFT sizes (about a minute)"
                     VERBATIM)
else()
  file(WRITE "${wisdom_source}"
       "namespace unshake {\nextern const char* const kFftWisdom;\n"
       "const char* const kFftWisdom = \"\";\n}  // namespace unshake\n")
endif()
target_sources(unshake_image PRIVATE "${wisdom_source}")
