// Estimating the noise level of an image from the image itself.
#pragma once

#include <opencv2/core.hpp>

namespace unshake {

// Standard deviation of additive white noise, from the absolute response to a Laplacian-
// difference mask that cancels smooth structure (Immerkær 1996), over the channels' mean.
// Edges are excluded by ignoring the strongest 10% of responses, which blurred images need little.
// `image`: CV_32FC1 or CV_32FC3 (BGR, estimated on its grey), at least 3×3.
double EstimateNoiseSigma(const cv::Mat& image);

}  // namespace unshake
