// Camera motions the tests share.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "unshake/motion/camera_motion.h"

namespace unshake::testing {

// A constant angular rate (rad/s, camera axes) from t = 0 for 0.5 s, sampled every 5 ms.
inline CameraMotion ConstantRate(const Eigen::Vector3d& rate) {
  constexpr int64_t kStepNs = 5000000;
  std::vector<int64_t> t;
  std::vector<Eigen::Vector3d> w;
  for (int i = 0; i <= 100; ++i) {
    t.push_back(i * kStepNs);
    w.push_back(rate);
  }
  return CameraMotion(t, w);
}

}  // namespace unshake::testing
