// Splitting an image into its channels, merging them back, and zeroed images, on both cores.
// At 6 MP each is tens of milliseconds on one core (OpenCV's split and merge run on one, and a
// fresh image's first touch costs a page fault per 4 KiB): the restoration's serial part.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace unshake {

// One single-channel image per channel of `image` (any depth).
std::vector<cv::Mat> SplitChannels(const cv::Mat& image);

// The channels (single-channel, one size and depth) as one image.
cv::Mat MergeChannels(const std::vector<cv::Mat>& channels);

// A zeroed image, its pages first touched by the threads in turn.
cv::Mat ZerosOnAllCores(cv::Size size, int type);

}  // namespace unshake
