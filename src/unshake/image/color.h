// sRGB transfer curve: blur happens in linear light, files hold sRGB.
#pragma once

#include <opencv2/core.hpp>

namespace unshake {

float SrgbToLinear(float v);
float LinearToSrgb(float v);

// Elementwise on CV_32F images of any channel count; values are clamped to [0, 1] on the way out.
cv::Mat SrgbToLinear(const cv::Mat& srgb);
cv::Mat LinearToSrgb(const cv::Mat& linear);

// An image as stored (CV_8U or CV_16U sRGB, 1 or 3 channels) to linear CV_32F: 8-bit through a
// table of the 256 values (a powf per sample costs more than decoding a video frame).
cv::Mat EncodedToLinear(const cv::Mat& encoded);

}  // namespace unshake
