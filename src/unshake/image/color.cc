#include "unshake/image/color.h"

#include <algorithm>
#include <cmath>

#include "unshake/util/errors.h"

namespace unshake {

float SrgbToLinear(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

float LinearToSrgb(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

template <float (*F)(float)>
static cv::Mat Apply(const cv::Mat& in) {
  Require(in.depth() == CV_32F, "colour conversion needs a CV_32F image");
  cv::Mat out(in.size(), in.type());
  const int n = in.cols * in.channels();
#pragma omp parallel for schedule(static)
  for (int y = 0; y < in.rows; ++y) {
    const float* src = in.ptr<float>(y);
    float* dst = out.ptr<float>(y);
    for (int i = 0; i < n; ++i) dst[i] = F(src[i]);
  }
  return out;
}

cv::Mat SrgbToLinear(const cv::Mat& srgb) { return Apply<SrgbToLinear>(srgb); }
cv::Mat LinearToSrgb(const cv::Mat& linear) { return Apply<LinearToSrgb>(linear); }

cv::Mat EncodedToLinear(const cv::Mat& encoded) {
  Require(encoded.depth() == CV_8U || encoded.depth() == CV_16U,
          "EncodedToLinear needs a CV_8U or CV_16U image");
  if (encoded.depth() == CV_16U) {
    cv::Mat unit;
    encoded.convertTo(unit, CV_MAKETYPE(CV_32F, encoded.channels()), 1.0 / 65535);
    return SrgbToLinear(unit);
  }
  static const cv::Mat table = [] {
    cv::Mat unit(1, 256, CV_32F);
    for (int i = 0; i < 256; ++i) unit.at<float>(i) = SrgbToLinear(i / 255.0f);
    return unit;
  }();
  cv::Mat linear;
  cv::LUT(encoded, table, linear);
  return linear;
}

}  // namespace unshake
