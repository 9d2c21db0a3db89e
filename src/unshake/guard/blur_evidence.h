// Does the blurred image show the blur its kernels predict? Per region, from the input alone.
//
// Gradients of sharp images are close to white, so a patch blurred by k has the gradient power
// spectrum E|∇B(ω)|² = s²|k(ω)|² + σ²|D(ω)|² (D: the derivative filter, σ the noise). The
// exponential likelihood of the measured spectrum is scored under the region's kernel and under
// alternatives (no blur; the blur half and 1.5 times as long; turned by 90°), s² fitted in each.
// The right kernel explains the patch better than all of them; a wrong log, offset or axes
// predicts a direction or length the photo does not have, and a photo taken while the camera
// was still scores "no blur" best.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "unshake/kernel/kernel_field.h"

namespace unshake {

struct BlurEvidence {
  cv::Rect patch;          // where it was measured, full-size pixels
  // (cost under an alternative − cost under the kernel) per frequency, the smallest over the
  // alternatives: no blur, half and 1.5x the blur, the blur turned by 90°. > 0: the kernel
  // explains the patch better than each of them.
  double evidence = 0;
  double cost_margin = 0;  // the same against no blur alone
  double texture = 0;      // rms gradient of the patch (linear units); low: no evidence either way
  bool measured = false;   // false where the patch had too little texture to say
};

// One measurement per tile of `field` (row-major), on the luminance of `blurred` (linear).
// `noise_sigma`: the input's noise in linear light.
std::vector<BlurEvidence> MeasureBlurEvidence(const cv::Mat& blurred, const KernelField& field,
                                              double noise_sigma);

}  // namespace unshake
