#include "unshake/image/convolve.h"

#include <gtest/gtest.h>

namespace unshake {
namespace {

TEST(ConvolveTest, FftEqualsDirect) {
  cv::RNG rng(5);
  for (int type : {CV_32FC1, CV_32FC3}) {
    for (cv::Size ks : {cv::Size(1, 1), cv::Size(5, 3), cv::Size(17, 31)}) {
      cv::Mat image(61, 77, type), kernel(ks, CV_32F);
      rng.fill(image, cv::RNG::UNIFORM, 0.0, 1.0);
      rng.fill(kernel, cv::RNG::UNIFORM, 0.0, 1.0);
      kernel /= cv::sum(kernel)[0];
      const cv::Mat direct = ConvolveDirect(image, kernel), fft = ConvolveFft(image, kernel);
      ASSERT_EQ(direct.size(), fft.size());
      ASSERT_EQ(direct.type(), fft.type());
      EXPECT_LT(cv::norm(direct, fft, cv::NORM_INF), 2e-5) << ks;
    }
  }
}

TEST(ConvolveTest, DeltaIsIdentityAndShiftFollowsTheConvention) {
  cv::Mat image(20, 30, CV_32F);
  cv::randu(image, 0.0f, 1.0f);
  cv::Mat k = cv::Mat::zeros(3, 3, CV_32F);
  k.at<float>(1, 2) = 1;  // centre + (1, 0): B(p) = L(p - (1, 0))
  const cv::Mat b = ConvolveFft(image, k);
  for (int y = 0; y < 20; ++y) {
    for (int x = 1; x < 30; ++x) EXPECT_NEAR(b.at<float>(y, x), image.at<float>(y, x - 1), 1e-5);
  }
}

TEST(ConvolveTest, EvenKernelIsAnError) {
  EXPECT_THROW(ConvolveFft(cv::Mat::zeros(8, 8, CV_32F), cv::Mat::ones(2, 3, CV_32F)),
               std::invalid_argument);
}

}  // namespace
}  // namespace unshake
