unshake_add_stage(sim DEPS unshake_util unshake_image unshake_sensor unshake_motion unshake_kernel
                  TEST_DEPS unshake_restore)
