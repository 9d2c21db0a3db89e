unshake_add_stage(sim DEPS unshake_restore)
