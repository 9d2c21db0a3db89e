#include "unshake/pipeline/face_adaptive.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

TEST(FaceAdaptive, FeatheredMaskIsOneOnTheFaceAndFallsToZero) {
  const cv::Rect box(40, 30, 50, 60);
  const cv::Mat mask = FeatheredMask({200, 150}, box, 12);
  EXPECT_FLOAT_EQ(mask.at<float>(30, 40), 1.0f);  // the box's corner stays whole
  EXPECT_FLOAT_EQ(mask.at<float>(89, 89), 1.0f);
  EXPECT_FLOAT_EQ(mask.at<float>(60, 89 + 13), 0.0f);    // past the feather
  EXPECT_NEAR(mask.at<float>(60, 89 + 6), 0.5f, 0.15f);  // half-way down
  for (int x = 89; x < 89 + 13; ++x) EXPECT_GE(mask.at<float>(60, x), mask.at<float>(60, x + 1));
}

// With a classifier that always chooses gentle, the face takes the gentle restoration and the
// rest of the photo keeps the full one; the trained one (docs/faces.md) keeps the full.
TEST(FaceAdaptive, GentleReplacesOnlyTheFace) {
  UNSHAKE_REQUIRE_DATA(path, "demo_images/astronaut.png");
  const cv::Mat sharp = ReadImage(path);
  cv::Mat kernel = cv::Mat::zeros(9, 9, CV_32F);
  kernel.row(4).setTo(1.0f / 9);
  cv::Mat blurred;
  cv::filter2D(sharp, blurred, -1, kernel, {-1, -1}, 0, cv::BORDER_REFLECT);
  const KernelField field = KernelField::Uniform(sharp.cols, sharp.rows, kernel);
  const cv::Mat full = sharp.clone();  // stands in for the full restoration
  FaceClassifier always_gentle;
  always_gentle.bias = 10;
  const FaceAdaptiveResult gentle = AdaptFaces(blurred, full, {}, field, 0.003, {}, always_gentle);
  ASSERT_EQ(gentle.faces.size(), 1u);
  EXPECT_TRUE(gentle.faces[0].gentle);
  const cv::Rect box = gentle.faces[0].face.box_px;
  EXPECT_GT(cv::norm(gentle.latent(box), full(box), cv::NORM_INF), 0.01);
  const cv::Rect far_corner(sharp.cols - 60, sharp.rows - 60, 60, 60);
  EXPECT_EQ(cv::norm(gentle.latent(far_corner), full(far_corner), cv::NORM_INF), 0.0);
  EXPECT_EQ(gentle.Report()["faces"][0]["restoration"], "gentle");

  // The trained model is its prior alone: it never chooses gentle, so no face is looked for.
  EXPECT_FALSE(FaceClassifier::Trained().CanChooseGentle(0.5));
  const FaceAdaptiveResult trained = AdaptFaces(blurred, full, {}, field, 0.003, {});
  EXPECT_FALSE(trained.searched);
  EXPECT_EQ(trained.Report()["searched"], false);
  EXPECT_EQ(cv::norm(trained.latent, full, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace unshake
