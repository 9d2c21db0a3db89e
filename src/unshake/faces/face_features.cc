#include "unshake/faces/face_features.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "unshake/image/color.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

cv::Mat SrgbLuminance(const cv::Mat& linear, const cv::Rect& box) {
  cv::Mat region = linear(box), gray;
  if (region.channels() == 3) {
    cv::cvtColor(region, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = region.clone();
  }
  cv::Mat clipped = cv::max(cv::min(gray, 1.0), 0.0);
  return LinearToSrgb(clipped);
}

double MeanGradient(const cv::Mat& gray) {
  cv::Mat gx, gy, magnitude;
  cv::Sobel(gray, gx, CV_32F, 1, 0, 3, 1.0 / 8);
  cv::Sobel(gray, gy, CV_32F, 0, 1, 3, 1.0 / 8);
  cv::magnitude(gx, gy, magnitude);
  return cv::mean(magnitude)[0];
}

double Percentile(const cv::Mat& gray, double fraction) {
  std::vector<float> v(gray.begin<float>(), gray.end<float>());
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(fraction * v.size()));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

std::vector<double> FaceFeatures::AsVector() const {
  return {sharpness_gain, contrast, brightness, brightness_spread,
          relative_size,  blur_px,  noise_sigma};
}

FaceFeatures MeasureFace(const cv::Mat& blurred_linear, const cv::Mat& deblurred_linear,
                         const cv::Rect& box, double blur_px, double noise_sigma) {
  const cv::Rect bounds(0, 0, blurred_linear.cols, blurred_linear.rows);
  Require(
      box.area() >= 4 && (box & bounds) == box && blurred_linear.size() == deblurred_linear.size(),
      "face features: the box must lie inside both images");
  const cv::Mat before = SrgbLuminance(blurred_linear, box);
  const cv::Mat after = SrgbLuminance(deblurred_linear, box);
  FaceFeatures f;
  f.sharpness_gain = MeanGradient(after) / std::max(MeanGradient(before), 1e-6);
  cv::Scalar mean, stddev;
  cv::meanStdDev(before, mean, stddev);
  f.brightness = mean[0];
  f.contrast = stddev[0];
  f.brightness_spread = Percentile(before, 0.9) - Percentile(before, 0.1);
  f.relative_size = std::sqrt(static_cast<double>(box.area()) / bounds.area());
  f.blur_px = blur_px;
  f.noise_sigma = noise_sigma;
  return f;
}

}  // namespace unshake
