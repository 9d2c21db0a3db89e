unshake_add_stage(util DEPS OpenMP::OpenMP_CXX)
