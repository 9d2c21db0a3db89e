#include "unshake/guard/ghost_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "unshake/guard/guard.h"
#include "unshake/restore/deconvolve.h"

namespace unshake {
namespace {

// Random rectangles of random grey levels on a 256 px square: edges in every direction.
cv::Mat Rectangles(int seed) {
  cv::RNG rng(seed);
  cv::Mat scene(256, 256, CV_32F, cv::Scalar(0.4));
  for (int i = 0; i < 40; ++i) {
    const cv::Point a(rng.uniform(0, 256), rng.uniform(0, 256));
    const cv::Point b(a.x + rng.uniform(8, 60), a.y + rng.uniform(8, 60));
    cv::rectangle(scene, a, b, cv::Scalar(rng.uniform(0.05, 0.95)), cv::FILLED);
  }
  return scene;
}

cv::Mat HorizontalBox(int length) {
  cv::Mat k = cv::Mat::zeros(length, length, CV_32F);
  k.row(length / 2).setTo(1.0f / length);
  return k;
}

cv::Mat Blurred(const cv::Mat& sharp, const cv::Mat& kernel) {
  cv::Mat blurred, noise(sharp.size(), CV_32F);
  cv::filter2D(sharp, blurred, CV_32F, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  cv::RNG(7).fill(noise, cv::RNG::NORMAL, 0, 0.003);
  return blurred + noise;
}

TEST(GhostCheck, KernelLineIsTheLineItsLengthAndAxis) {
  const cv::Point2d h = KernelLinePx(HorizontalBox(31));
  EXPECT_NEAR(std::fabs(h.x), 31, 1.0);
  EXPECT_NEAR(h.y, 0, 1e-6);
  cv::Mat diagonal = cv::Mat::zeros(21, 21, CV_32F);
  for (int i = 0; i < 21; ++i) diagonal.at<float>(i, i) = 1.0f / 21;
  const cv::Point2d d = KernelLinePx(diagonal);
  EXPECT_NEAR(std::fabs(d.x), std::fabs(d.y), 1e-6);
  EXPECT_NEAR(std::hypot(d.x, d.y), 21 * std::sqrt(2.0), 1.5);
}

// An image plus its copy 30 px along correlates with itself 30 px along; the image alone and
// the blurred image (whose derivative is the box itself, no longer than the lag) do not.
TEST(GhostCheck, CopiesAKernelLengthApartCorrelate) {
  const cv::Mat scene = Rectangles(1);
  cv::Mat copy;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 30, 0, 1, 0);
  cv::warpAffine(scene, copy, shift, scene.size(), cv::INTER_NEAREST, cv::BORDER_REFLECT);
  const cv::Point2d line(30, 0);
  EXPECT_GT(GhostCorrelation(scene + 0.6 * copy, line), 0.35);
  EXPECT_LT(GhostCorrelation(scene, line), 0.15);
  EXPECT_LT(GhostCorrelation(Blurred(scene, HorizontalBox(31)), line), 0.15);
  EXPECT_EQ(GhostCorrelation(scene, cv::Point2d(3, 0)), 0);  // too short for ghosts
}

// The physics: blurred by a 61 px line, restored with that line no region ghosts; restored with
// a 41 px line (a near object's parallax missed) the edges come back a kernel length apart, and
// regions keep the input, which brings the result closer to the scene.
TEST(GhostCheck, TooShortAKernelKeepsTheInputWhereTheRightOneDeblurs) {
  const cv::Mat sharp = Rectangles(2);
  const cv::Mat blurred = Blurred(sharp, HorizontalBox(61));
  DeconvOptions deconv;
  deconv.noise_sigma = 0.003;
  const GhostCheckOptions options;
  for (int length : {61, 41}) {
    const KernelField field = KernelField::Uniform(256, 256, HorizontalBox(length));
    const cv::Mat latent = DeconvolveField(blurred, field, deconv).latent;
    const GhostCheck check = CheckGhosts(blurred, latent, field, options);
    ASSERT_TRUE(check.measured);
    EXPECT_EQ(check.regions.size(), 9u);  // 154 px regions (2.5 kernels), half overlapping
    if (length == 61) {
      EXPECT_EQ(check.regions_kept, 0);
      EXPECT_TRUE(check.deblurred_weight.empty());
      continue;
    }
    EXPECT_GE(check.regions_kept, 2);
    EXPECT_FALSE(check.AllKept());
    ASSERT_FALSE(check.deblurred_weight.empty());
    double lowest, highest;
    cv::minMaxLoc(check.deblurred_weight, &lowest, &highest);
    EXPECT_GE(lowest, 0);
    EXPECT_LE(highest, 1 + 1e-6);
    cv::Mat blended = latent.clone();
    BlendWithInput(blurred, check.deblurred_weight, blended);
    EXPECT_GT(cv::PSNR(sharp, blended, 1.0), cv::PSNR(sharp, latent, 1.0) + 0.1);
  }
}

// Copies 31 px along in an output whose input has edges are ghosts; in a flat noisy input, the
// same copies of its noise (what the deconvolution amplifies at a kernel's near-zeros) are not.
TEST(GhostCheck, CopiesOfNoiseInAFlatRegionAreNoGhosts) {
  const KernelField field = KernelField::Uniform(256, 256, HorizontalBox(31));
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 31, 0, 1, 0);
  auto with_copy = [&](const cv::Mat& image) {
    cv::Mat copy;
    cv::warpAffine(image, copy, shift, image.size(), cv::INTER_NEAREST, cv::BORDER_REFLECT);
    return cv::Mat(image + 0.6 * copy);
  };
  cv::Mat noise(256, 256, CV_32F);
  cv::RNG(3).fill(noise, cv::RNG::NORMAL, 0, 0.03);
  const cv::Mat flat = 0.5 + noise;
  const GhostCheck on_flat = CheckGhosts(flat, with_copy(flat), field, GhostCheckOptions{});
  ASSERT_TRUE(on_flat.measured);
  EXPECT_EQ(on_flat.regions_kept, 0);
  const cv::Mat scene = Blurred(Rectangles(4), HorizontalBox(31));
  const GhostCheck on_edges =
      CheckGhosts(scene, with_copy(Rectangles(4)), field, GhostCheckOptions{});
  EXPECT_GT(on_edges.regions_kept, 0);
  for (const GhostRegion& r : on_flat.regions) EXPECT_LT(r.input_contrast, 1.5);
}

TEST(GhostCheck, ABlurTooShortForGhostsIsNotMeasured) {
  const cv::Mat sharp = Rectangles(3);
  const KernelField field = KernelField::Uniform(256, 256, HorizontalBox(3));
  const GhostCheck check = CheckGhosts(sharp, sharp, field, GhostCheckOptions{});
  EXPECT_FALSE(check.measured);
  EXPECT_FALSE(check.AllKept());
}

}  // namespace
}  // namespace unshake
