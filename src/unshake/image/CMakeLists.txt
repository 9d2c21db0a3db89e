# Photo metadata (EXIF, XMP, ICC) through Exiv2 (photo_metadata.h).
pkg_check_modules(EXIV2 REQUIRED IMPORTED_TARGET exiv2)
# The codecs directly (codecs.cc), not opencv_imgcodecs: its ~140 shared libraries cost every
# CLI call ~0.15 s of start-up. Tests and benchmarks that call cv::imread link it themselves.
unshake_add_stage(image DEPS unshake_util opencv_core opencv_imgproc PNG::PNG JPEG::JPEG TIFF::TIFF
                  PkgConfig::LIBDEFLATE PkgConfig::EXIV2
                  PkgConfig::FFTW3F ${FFTW3F_OMP_LIBRARY} TEST_DEPS opencv_imgcodecs)
