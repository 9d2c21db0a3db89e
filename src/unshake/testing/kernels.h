// Exposures, kernels, kernel measures and random images the tests share.
#pragma once

#include <cmath>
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

// A straight motion blur: `length` px at `angle` (radians), odd size, sum 1.
inline cv::Mat LineKernel(int length, double angle) {
  const int size = length | 1;
  cv::Mat k = cv::Mat::zeros(size, size, CV_32F);
  const double c = size / 2;
  for (int i = 0; i < 4 * size; ++i) {
    const double t = (i / (4.0 * size) - 0.5) * (length - 1);
    k.at<float>(static_cast<int>(std::lround(c + t * std::sin(angle))),
                static_cast<int>(std::lround(c + t * std::cos(angle)))) += 1;
  }
  return k / cv::sum(k)[0];
}

// Uniform noise in [0, 1).
inline cv::Mat RandomImage(cv::Size size, int type, uint64_t seed) {
  cv::Mat m(size, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0.0, 1.0);
  return m;
}

}  // namespace unshake::testing
