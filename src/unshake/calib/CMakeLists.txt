# Ceres lives only here (DESIGN.md). The simulator is a test-only dependency: the calibration
# tests blur real photos with real gyro windows to have a known answer.
set(calib_deps unshake_restore opencv_features2d opencv_calib3d)
if(Ceres_FOUND)
  list(APPEND calib_deps Ceres::ceres)
endif()
unshake_add_stage(calib DEPS ${calib_deps} TEST_DEPS unshake_sim)
if(Ceres_FOUND)
  target_compile_definitions(unshake_calib PRIVATE UNSHAKE_HAVE_CERES=1)
endif()
