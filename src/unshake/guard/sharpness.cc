#include "unshake/guard/sharpness.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "unshake/image/color.h"
#include "unshake/util/errors.h"

namespace unshake {

double GradientSparsity(const cv::Mat& linear_image) {
  Require(linear_image.depth() == CV_32F && linear_image.rows > 2 && linear_image.cols > 2,
          "sharpness needs a CV_32F image of at least 3x3");
  cv::Mat gray;
  if (linear_image.channels() == 3)
    cv::cvtColor(linear_image, gray, cv::COLOR_BGR2GRAY);
  else
    gray = linear_image;
  // Perceptual units: the measure should not be dominated by the highlights.
  gray = LinearToSrgb(gray);
  double l1 = 0, l2 = 0;
  for (int y = 0; y + 1 < gray.rows; ++y) {
    const float* r0 = gray.ptr<float>(y);
    const float* r1 = gray.ptr<float>(y + 1);
    for (int x = 0; x + 1 < gray.cols; ++x) {
      const double gx = r0[x + 1] - r0[x], gy = r1[x] - r0[x];
      const double g = std::sqrt(gx * gx + gy * gy);
      l1 += g;
      l2 += g * g;
    }
  }
  Require(l2 > 0, "sharpness of a flat image is undefined");
  const double n = static_cast<double>(gray.rows - 1) * (gray.cols - 1);
  return (l1 / n) / std::sqrt(l2 / n);
}

}  // namespace unshake
