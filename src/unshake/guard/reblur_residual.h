// Does re-blurring the result explain the input? The restored latent, blurred again by the
// kernel field it was restored with (restore/blur_field.h), against the input, per block: the
// RMS of the difference over the input's noise level. With the right kernels the difference is
// the noise and what the prior smoothed away; where the kernels are wrong (another moment's
// log, a near object whose parallax the kernels miss) the latent that the prior allows cannot
// explain the blur, and the difference holds the input's edges. Used by the guard (guard.h)
// after restoring; docs/guard.md has the measurements.
#pragma once

#include <opencv2/core.hpp>

#include "unshake/kernel/kernel_field.h"

namespace unshake {

struct ReblurResidual {
  cv::Mat ratio;  // CV_32FC1, one value per block: RMS(blur(latent) − input) / noise σ
  int block_px = 0;
  cv::Mat valid;  // CV_8UC1, per block: 1 where the block lies inside the frame's margin
};

// `blurred` and `latent` linear (CV_32FC1/3, the same size); `noise_sigma` the input's noise,
// linear. Blocks within half the largest kernel of the frame's edge are not valid (the border
// is where the restoration's boundary model, not the kernels, decides).
ReblurResidual MeasureReblurResidual(const cv::Mat& blurred, const cv::Mat& latent,
                                     const KernelField& field, double noise_sigma,
                                     int block_px = 64);

}  // namespace unshake
