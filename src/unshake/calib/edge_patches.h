// Where the calibration's image measures look: square windows with edges in two directions
// (a 2-D kernel needs them; one straight edge constrains it along one axis only) and no clipped
// pixels (clipping breaks B = L ⊛ k).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace unshake {

struct EdgePatch {
  cv::Rect rect;
  Eigen::Vector2d centre;  // pixel coordinates of the window's centre
  double texture = 0;      // the gradients' structure tensor, smallest eigenvalue, per pixel
};

// Forward differences of a CV_32FC1 image (replicated border: 0 on the last column / row).
void ForwardDifferences(const cv::Mat& grey, cv::Mat& gx, cv::Mat& gy);

// `wanted` clipped to the image and made even.
int PatchSide(int wanted, const cv::Size& image);

// Up to `count` windows of `side` px on a grid of stride max(8, side/4), best texture first,
// none overlapping another by more than half, none with more than `max_saturated_fraction` of
// pixels at 0.98 or above. `gx`, `gy`: the gradients the texture is measured on.
std::vector<EdgePatch> ChooseEdgePatches(const cv::Mat& grey, const cv::Mat& gx, const cv::Mat& gy,
                                         int side, int count, double max_saturated_fraction);

}  // namespace unshake
