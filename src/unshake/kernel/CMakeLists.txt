unshake_add_stage(kernel DEPS unshake_motion)
