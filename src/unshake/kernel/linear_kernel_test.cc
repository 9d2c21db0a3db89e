#include "unshake/kernel/linear_kernel.h"

#include <gtest/gtest.h>

#include "unshake/kernel/psf.h"

namespace unshake {
namespace {

// Support of a kernel along x: first and last column with weight, relative to the centre.
std::pair<int, int> Support(const cv::Mat& k) {
  int lo = k.cols, hi = -1;
  for (int y = 0; y < k.rows; ++y) {
    for (int x = 0; x < k.cols; ++x) {
      if (k.at<float>(y, x) > 1e-6f) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    }
  }
  return {lo - k.cols / 2, hi - k.cols / 2};
}

TEST(LinearKernel, PlainExposureIsACentredBox) {
  const cv::Mat k = LinearKernel({900, 0}, ShutterTimeline::Plain(20'000'000));  // 18 px
  EXPECT_EQ(k.rows % 2, 1);
  EXPECT_NEAR(cv::sum(k)[0], 1.0, 1e-5);
  const Eigen::Vector2d c = KernelCentroid(k);
  EXPECT_NEAR(c.x(), 0, 1e-3);
  EXPECT_NEAR(c.y(), 0, 1e-3);
  const auto [lo, hi] = Support(k);
  EXPECT_EQ(lo, -9);
  EXPECT_EQ(hi, 9);
  // Uniform inside.
  const int cy = k.rows / 2, cx = k.cols / 2;
  for (int x = -7; x <= 7; ++x) EXPECT_NEAR(k.at<float>(cy, cx + x), 1.0 / 18, 1e-4);
}

TEST(LinearKernel, CodeLaysItsOpenChopsAlongTheMotion) {
  // 1 ms chops at 1000 px/s: one pixel per chop. Code 1100101: 7 px window, centred.
  const FlutterCode code = ParseFlutterCode("1100101");
  const ShutterTimeline s = ShutterTimeline::Coded(code, 1'000'000);
  EXPECT_EQ(s.window_ns(), 7'000'000);
  EXPECT_EQ(s.open_ns(), 4'000'000);
  ASSERT_EQ(s.OpenIntervalsNs().size(), 3u);  // runs 11, 1, 1
  const cv::Mat k = LinearKernel({1000, 0}, s, {.max_step_px = 0.01});
  const int cy = k.rows / 2, cx = k.cols / 2;
  // Chop j covers displacements [j - 3.5, j - 2.5] px: its weight lands mostly on pixel j - 3.
  std::vector<double> col(7);
  for (int j = 0; j < 7; ++j) col[j] = k.at<float>(cy, cx + j - 3);
  for (int j = 0; j < 7; ++j) {
    if (code.bits[j]) {
      EXPECT_GT(col[j], 0.12) << j;
    } else {
      EXPECT_LT(col[j], 0.13) << j;  // only spill from open neighbours
    }
  }
  // The centroid is the mean open displacement: chops 0,1,4,6 -> (-3 -2 +1 +3)/4 = -0.25 px.
  EXPECT_NEAR(KernelCentroid(k).x(), -0.25, 0.01);
  // Motion to the left mirrors it; vertical motion turns it.
  EXPECT_NEAR(KernelCentroid(LinearKernel({-1000, 0}, s)).x(), 0.25, 0.01);
  EXPECT_NEAR(KernelCentroid(LinearKernel({0, 1000}, s)).y(), -0.25, 0.01);
}

TEST(LinearKernel, RaskarCodeSpansItsWindow) {
  const ShutterTimeline s = ShutterTimeline::Coded(RaskarCode(), 1'000'000);
  EXPECT_NEAR(LinearBlurLengthPx({900, 0}, s), 46.8, 1e-9);
  const cv::Mat k = LinearKernel({900, 0}, s);
  const auto [lo, hi] = Support(k);
  EXPECT_EQ(lo, -24);
  EXPECT_EQ(hi, 24);
  EXPECT_NEAR(cv::sum(k)[0], 1.0, 1e-5);
}

TEST(LinearKernel, RejectsBadTimelines) {
  EXPECT_THROW(ShutterTimeline::Plain(0), std::invalid_argument);
  EXPECT_THROW(ShutterTimeline::Coded(RaskarCode(), 0), std::invalid_argument);
  ShutterTimeline both = ShutterTimeline::Coded(RaskarCode(), 1000);
  both.exposure_ns = 5;
  EXPECT_THROW(both.Validate(), std::invalid_argument);
  EXPECT_THROW(LinearKernel({NAN, 0}, ShutterTimeline::Plain(1000)), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
