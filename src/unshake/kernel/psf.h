// Rasterizing a trajectory into a blur kernel (PSF) in the convention B = L ⊛ k.
#pragma once

#include <opencv2/core.hpp>

#include "unshake/kernel/trajectory.h"

namespace unshake {

// Splats each displacement bilinearly (weighted) at centre + d: odd size just big enough for
// the largest displacement (square), CV_32FC1, sum 1, not re-centred.
cv::Mat RasterizePsf(const Trajectory& trajectory);

// A kernel's centroid relative to its centre pixel, in pixels (x, y).
Eigen::Vector2d KernelCentroid(const cv::Mat& kernel);

// Normalized cross-correlation of two kernels aligned at their centre pixels.
double KernelCorrelation(const cv::Mat& a, const cv::Mat& b);

}  // namespace unshake
