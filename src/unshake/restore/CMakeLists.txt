unshake_add_stage(restore DEPS unshake_kernel)
