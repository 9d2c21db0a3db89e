// sRGB transfer curve: blur happens in linear light, files hold sRGB.
#pragma once

#include <opencv2/core.hpp>

namespace unshake {

float SrgbToLinear(float v);
float LinearToSrgb(float v);

// Elementwise on CV_32F images of any channel count; values are clamped to [0, 1] on the way out.
cv::Mat SrgbToLinear(const cv::Mat& srgb);
cv::Mat LinearToSrgb(const cv::Mat& linear);

}  // namespace unshake
