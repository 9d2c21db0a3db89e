#include "unshake/restore/noise.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "unshake/util/errors.h"

namespace unshake {

double EstimateNoiseSigma(const cv::Mat& image) {
  Require(image.depth() == CV_32F && image.rows >= 3 && image.cols >= 3,
          "noise estimate needs a CV_32F image of at least 3x3");
  cv::Mat gray;
  if (image.channels() == 3)
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else
    gray = image;
  const cv::Mat mask = (cv::Mat_<float>(3, 3) << 1, -2, 1, -2, 4, -2, 1, -2, 1);
  cv::Mat response;
  cv::filter2D(gray, response, CV_32F, mask, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  std::vector<float> values;
  values.reserve(static_cast<std::size_t>(gray.rows - 2) * (gray.cols - 2));
  for (int y = 1; y < gray.rows - 1; ++y) {
    const float* r = response.ptr<float>(y);
    for (int x = 1; x < gray.cols - 1; ++x) values.push_back(std::fabs(r[x]));
  }
  // Mean of |response| over the quietest 90%: for Gaussian noise the mask's response has
  // std 6σ, so E|r| = 6σ·sqrt(2/π); trimming the top 10% scales that by a known factor.
  const std::size_t keep = values.size() * 9 / 10;
  std::nth_element(values.begin(), values.begin() + keep, values.end());
  double sum = 0;
  for (std::size_t i = 0; i < keep; ++i) sum += values[i];
  const double trimmed_mean = sum / std::max<std::size_t>(keep, 1);
  // For |N(0, s²)| the mean below its 90% quantile is 0.6573·s (vs 0.7979·s untrimmed).
  return trimmed_mean / (6.0 * 0.6573);
}

}  // namespace unshake
