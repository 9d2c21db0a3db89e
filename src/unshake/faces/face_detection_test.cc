#include "unshake/faces/face_detection.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "unshake/image/color.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

cv::Mat ReadLinear(const std::string& path) {
  cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  cv::Mat f;
  bgr.convertTo(f, CV_32F, 1.0 / 255);
  return SrgbToLinear(f);
}

// The astronaut portrait (scikit-image's sample: Eileen Collins) has one face, upper middle.
TEST(FaceDetection, FindsTheAstronautsFace) {
  UNSHAKE_REQUIRE_DATA(path, "demo_images/astronaut.png");
  const cv::Mat image = ReadLinear(path.string());
  const std::vector<Face> faces = DetectFaces(image);
  ASSERT_EQ(faces.size(), 1u);
  const cv::Rect& box = faces[0].box_px;
  // Her face spans about x 160–250, y 60–160 of the 512×512 image (looked at by eye).
  const cv::Point centre = (box.tl() + box.br()) / 2;
  EXPECT_NEAR(centre.x, 205, 30);
  EXPECT_NEAR(centre.y, 110, 30);
  EXPECT_GT(box.width, 60);
  EXPECT_LT(box.width, 140);
}

TEST(FaceDetection, FindsNoFaceInAFlatImageOrNoise) {
  cv::Mat flat(240, 320, CV_32FC3, cv::Scalar::all(0.2));
  EXPECT_TRUE(DetectFaces(flat).empty());
  cv::Mat noise(240, 320, CV_32FC1);
  cv::randu(noise, 0.0, 1.0);
  EXPECT_TRUE(DetectFaces(noise).empty());
}

// A face shrunk to 50 px still counts, at the default smallest face of 40 px.
TEST(FaceDetection, FindsASmallFaceInALargerScene) {
  UNSHAKE_REQUIRE_DATA(path, "demo_images/astronaut.png");
  const cv::Mat image = ReadLinear(path.string());
  cv::Mat small;
  cv::resize(image, small, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  cv::Mat scene(600, 800, CV_32FC3, cv::Scalar::all(0.3));
  small.copyTo(scene(cv::Rect(500, 300, small.cols, small.rows)));
  const std::vector<Face> faces = DetectFaces(scene);
  ASSERT_EQ(faces.size(), 1u);
  const cv::Point centre = (faces[0].box_px.tl() + faces[0].box_px.br()) / 2;
  EXPECT_NEAR(centre.x, 500 + 205 / 2, 20);
  EXPECT_NEAR(centre.y, 300 + 110 / 2, 20);
}

}  // namespace
}  // namespace unshake
