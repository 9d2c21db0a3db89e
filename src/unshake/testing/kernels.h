// Exposures and kernel measures the kernel tests share.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

#include "unshake/sensor/camera.h"

namespace unshake::testing {

inline Exposure MakeExposure(int64_t start_ns, int64_t duration_ns, int64_t readout_ns = 0) {
  Exposure e;
  e.start_ns = start_ns;
  e.duration_ns = duration_ns;
  e.readout_ns = readout_ns;
  return e;
}

// The extent along x of a kernel's support: last minus first column holding mass.
inline int SupportWidth(const cv::Mat& k) {
  int first = -1, last = -1;
  for (int x = 0; x < k.cols; ++x) {
    if (cv::sum(k.col(x))[0] > 1e-4) {
      if (first < 0) first = x;
      last = x;
    }
  }
  return last - first;
}

}  // namespace unshake::testing
