#include "unshake/restore/low_light.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "unshake/image/metrics.h"

namespace unshake {
namespace {

// Smooth shapes with edges, in linear light.
cv::Mat Scene() {
  cv::Mat scene(160, 200, CV_32FC3, cv::Scalar(0.15, 0.2, 0.25));
  cv::circle(scene, {70, 80}, 40, cv::Scalar(0.6, 0.5, 0.3), -1);
  cv::rectangle(scene, cv::Rect(120, 30, 50, 100), cv::Scalar(0.05, 0.4, 0.7), -1);
  cv::GaussianBlur(scene, scene, cv::Size(), 1.0);
  return scene;
}

TEST(LowLight, RemovesResidualNoiseFromANoisyResult) {
  const cv::Mat clean = Scene();
  cv::Mat noise(clean.size(), clean.type()), noisy;
  cv::randn(noise, 0, 0.03);
  noisy = clean + noise;
  const LowLightResult r = DenoiseResidual(noisy, 0.03, {});
  ASSERT_TRUE(r.applied);
  EXPECT_GT(r.residual_noise, 2.0);  // code values: σ 0.03 linear is ~3–8 in sRGB here
  EXPECT_GT(Psnr(clean, r.latent), Psnr(clean, noisy) + 3.0);
}

TEST(LowLight, LeavesCleanPhotosAlone) {
  const cv::Mat clean = Scene();
  const LowLightResult r = DenoiseResidual(clean, 0.003, {});
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(cv::norm(r.latent, clean, cv::NORM_INF), 0.0);
  LowLightOptions bad;
  bad.strength_scale = -1;
  EXPECT_THROW(DenoiseResidual(clean, 0.03, bad), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
