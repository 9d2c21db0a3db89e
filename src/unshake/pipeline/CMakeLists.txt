unshake_add_stage(pipeline DEPS unshake_util unshake_image unshake_sensor unshake_motion
                  unshake_kernel unshake_restore unshake_calib unshake_guard unshake_faces
                  TEST_DEPS unshake_sim)
