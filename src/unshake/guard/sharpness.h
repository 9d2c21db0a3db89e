// No-reference sharpness measures, for judging results without a sharp original.
#pragma once

#include <opencv2/core.hpp>

namespace unshake {

// The normalized sparsity of the image gradients, ||∇I||₁ / ||∇I||₂ over pixels (Krishnan et
// al. 2011), on the luminance in sRGB units. Blur spreads gradients out and raises it, and so do
// noise and ringing; a sharp, clean image has the lowest value. Scale-invariant in contrast.
double GradientSparsity(const cv::Mat& linear_image);

}  // namespace unshake
