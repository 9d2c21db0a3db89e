// Full-reference quality measures.
#pragma once

#include <opencv2/core.hpp>

namespace unshake {

// PSNR in dB for images in [0, 1] (peak 1), over `border`-trimmed interiors.
double Psnr(const cv::Mat& reference, const cv::Mat& image, int border = 0);

// Mean SSIM (Wang et al. 2004, Gaussian window σ = 1.5, K1 = 0.01, K2 = 0.03), over channels.
double Ssim(const cv::Mat& reference, const cv::Mat& image, int border = 0);

}  // namespace unshake
