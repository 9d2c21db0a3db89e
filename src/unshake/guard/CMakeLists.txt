unshake_add_stage(guard DEPS unshake_util unshake_image unshake_sensor unshake_kernel
                  unshake_restore unshake_calib)
