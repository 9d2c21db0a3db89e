#include "unshake/guard/guard.h"

#include <gtest/gtest.h>

namespace unshake {
namespace {

// A horizontal line of n pixels has variance (n² − 1)/12 along x: its equivalent line length
// is sqrt(n² − 1 − 2), within a pixel of n for n ≥ 5.
TEST(Guard, KernelBlurOfALineIsItsLength) {
  for (int n : {5, 11, 31}) {
    cv::Mat k = cv::Mat::zeros(n, n, CV_32F);
    k.row(n / 2).setTo(1.0f / n);
    EXPECT_NEAR(KernelBlurPx(k), n, 1.0) << n;
  }
  cv::Mat dot = cv::Mat::zeros(5, 5, CV_32F);
  dot.at<float>(2, 2) = 1;
  EXPECT_LT(KernelBlurPx(dot), 1.0);
}

TEST(Guard, BlurCategoriesAreTheSeeds) {
  EXPECT_EQ(BlurCategory(0.3)["index"], 1);
  EXPECT_EQ(BlurCategory(11.0)["index"], 1);
  EXPECT_EQ(BlurCategory(11.5)["index"], 2);
  EXPECT_EQ(BlurCategory(21.0)["index"], 2);
  EXPECT_EQ(BlurCategory(40.0)["index"], 3);
  EXPECT_EQ(BlurCategory(61.0)["index"], 4);
  EXPECT_EQ(BlurCategory(175.0)["index"], 5);
  EXPECT_EQ(BlurCategory(175.0)["label"], "> 61 px");
  EXPECT_EQ(BlurCategory(30.0)["label"], "<= 41 px");
}

}  // namespace
}  // namespace unshake
