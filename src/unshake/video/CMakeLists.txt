# Video files are read and written through FFmpeg's libraries (video_file.h).
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
unshake_add_stage(video DEPS unshake_pipeline opencv_video PkgConfig::LIBAV TEST_DEPS unshake_sim)
