// Side-by-side pictures for comparisons (the demo's before/after).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace unshake {

// The images (CV_32F, 1 or 3 channels, any sizes) left to right on one CV_32FC3 canvas of the
// tallest height, separated by `gap` white pixels.
cv::Mat SideBySide(const std::vector<cv::Mat>& images, int gap = 4);

}  // namespace unshake
