# Video files are read and written through FFmpeg's libraries (video_file.h).
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
unshake_add_stage(video DEPS unshake_util unshake_image unshake_sensor unshake_motion
                  unshake_kernel unshake_restore unshake_guard opencv_video PkgConfig::LIBAV TEST_DEPS unshake_sim)
