// What a face region looks like, before and after deblurring: the measures the face classifier
// (face_classifier.h) decides from.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace unshake {

struct FaceFeatures {
  // Mean gradient magnitude of the deblurred face over the blurred one's (sRGB luminance):
  // how much the restoration sharpened, or rang.
  double sharpness_gain = 1;
  double contrast = 0;           // standard deviation of the blurred face's sRGB luminance
  double brightness = 0;         // its mean, sRGB [0, 1]
  double brightness_spread = 0;  // its 90th less its 10th percentile
  double relative_size = 0;      // sqrt(face area / image area)
  double blur_px = 0;            // the face's kernel, as guard/guard.h's KernelBlurPx
  double noise_sigma = 0;        // the photo's estimated noise, linear

  // In the order the classifier's weights are stored.
  std::vector<double> AsVector() const;
  static constexpr int kCount = 7;
};

// The features of `box` (within both images), given the face's blur and the photo's noise.
FaceFeatures MeasureFace(const cv::Mat& blurred_linear, const cv::Mat& deblurred_linear,
                         const cv::Rect& box, double blur_px, double noise_sigma);

}  // namespace unshake
