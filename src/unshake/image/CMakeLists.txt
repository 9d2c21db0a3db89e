unshake_add_stage(image DEPS unshake_util opencv_core opencv_imgproc opencv_imgcodecs
                  PkgConfig::FFTW3F ${FFTW3F_OMP_LIBRARY})
