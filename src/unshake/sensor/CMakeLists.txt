unshake_add_stage(sensor DEPS unshake_util Eigen3::Eigen nlohmann_json::nlohmann_json
                  TEST_DEPS opencv_calib3d)
