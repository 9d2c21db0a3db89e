unshake_add_stage(guard DEPS unshake_calib)
