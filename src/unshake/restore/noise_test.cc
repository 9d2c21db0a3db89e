#include "unshake/restore/noise.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace unshake {
namespace {

// The estimate as it is defined: the mean of the 90% smallest |mask response| of the interior
// over 6·0.6573.
double Definition(const cv::Mat& grey) {
  const cv::Mat mask = (cv::Mat_<float>(3, 3) << 1, -2, 1, -2, 4, -2, 1, -2, 1);
  cv::Mat response;
  cv::filter2D(grey, response, CV_32F, mask, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  std::vector<float> v;
  for (int y = 1; y < grey.rows - 1; ++y) {
    for (int x = 1; x < grey.cols - 1; ++x) v.push_back(std::fabs(response.at<float>(y, x)));
  }
  const std::size_t keep = v.size() * 9 / 10;
  std::nth_element(v.begin(), v.begin() + keep, v.end());
  double sum = 0;
  for (std::size_t i = 0; i < keep; ++i) sum += v[i];
  return sum / keep / (6.0 * 0.6573);
}

// A smooth ramp and a few edges, plus white Gaussian noise of σ `sigma`.
cv::Mat Scene(int rows, int cols, double sigma) {
  cv::Mat image(rows, cols, CV_32F);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      image.at<float>(y, x) = 0.2f + 0.5f * x / cols + ((x / 97 + y / 61) % 2 ? 0.2f : 0.0f);
    }
  }
  cv::Mat noise(rows, cols, CV_32F);
  cv::theRNG().state = 12345;
  cv::randn(noise, 0, sigma);
  return image + noise;
}

TEST(NoiseSigma, MatchesItsDefinitionOnOneThreadAndOnAll) {
  for (const cv::Size size : {cv::Size(40, 30), cv::Size(1200, 900)}) {  // below and above
    const cv::Mat grey = Scene(size.height, size.width, 0.01);
    const double expected = Definition(grey);
    // The response is computed in float in another order of the nine products than
    // filter2D's: ~1e-7 of each, averaged over the pixels.
    EXPECT_NEAR(EstimateNoiseSigma(grey), expected, 1e-6 * expected) << size;
    cv::Mat bgr;
    cv::merge(std::vector<cv::Mat>{grey, grey, grey}, bgr);
    EXPECT_NEAR(EstimateNoiseSigma(bgr), expected, 1e-5 * expected) << size;  // via cvtColor
  }
}

TEST(NoiseSigma, RecoversTheNoiseOfAStructuredScene) {
  for (double sigma : {0.002, 0.01, 0.05}) {
    EXPECT_NEAR(EstimateNoiseSigma(Scene(600, 800, sigma)), sigma, 0.05 * sigma) << sigma;
  }
  EXPECT_LT(EstimateNoiseSigma(Scene(600, 800, 0)), 1e-4);
}

}  // namespace
}  // namespace unshake
