# Ceres lives only here (DESIGN.md). The simulator is a test-only dependency: the calibration
# tests blur real photos with real gyro windows to have a known answer.
unshake_add_stage(calib DEPS unshake_util unshake_image unshake_sensor unshake_motion
                  unshake_kernel unshake_restore opencv_features2d opencv_calib3d Ceres::ceres
                  TEST_DEPS unshake_sim)
