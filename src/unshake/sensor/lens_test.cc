// The lens models against OpenCV's own implementations (cv::fisheye, cv::projectPoints,
// cv::undistortPoints): the same coefficients must put every ray at the same point.
#include "unshake/sensor/lens.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <vector>

namespace unshake {
namespace {

// GoPro HERO10 Black, Wide (Gyroflow's official profile): a strong fisheye.
LensDistortion GoProFisheye() {
  LensDistortion lens;
  lens.model = LensModel::kFisheye;
  lens.coeffs = {0.034213889574164644, 0.06767320765357862, -0.07408969996955275,
                 0.029944425249175583, 0};
  return lens;
}

// A phone-like barrel lens with a little decentring.
LensDistortion BarrelBrownConrady() {
  LensDistortion lens;
  lens.model = LensModel::kBrownConrady;
  lens.coeffs = {-0.28, 0.09, 0.0012, -0.0007, -0.012};
  return lens;
}

std::vector<cv::Point2d> NormalizedGrid(double reach) {
  std::vector<cv::Point2d> points;
  for (int j = -4; j <= 4; ++j) {
    for (int i = -6; i <= 6; ++i) points.emplace_back(reach * i / 6.0, reach * j / 6.0);
  }
  return points;
}

cv::Mat Identity() { return cv::Mat::eye(3, 3, CV_64F); }

TEST(Lens, FisheyeDistortsLikeCvFisheye) {
  const LensDistortion lens = GoProFisheye();
  const std::vector<cv::Point2d> undistorted = NormalizedGrid(2.0);  // up to 70° off the axis
  std::vector<cv::Point2d> expected;
  cv::fisheye::distortPoints(undistorted, expected, Identity(),
                             cv::Mat(lens.coeffs).rowRange(0, 4));
  for (std::size_t i = 0; i < undistorted.size(); ++i) {
    const Eigen::Vector2d d = lens.Distort({undistorted[i].x, undistorted[i].y, 1.0});
    EXPECT_NEAR(d.x(), expected[i].x, 1e-12) << i;
    EXPECT_NEAR(d.y(), expected[i].y, 1e-12) << i;
    // A ray's scale does not matter.
    EXPECT_NEAR((lens.Distort({3 * undistorted[i].x, 3 * undistorted[i].y, 3.0}) - d).norm(), 0,
                1e-12);
  }
}

TEST(Lens, FisheyeUndistortsLikeCvFisheye) {
  const LensDistortion lens = GoProFisheye();
  const std::vector<cv::Point2d> distorted = NormalizedGrid(1.1);
  std::vector<cv::Point2d> expected;
  cv::fisheye::undistortPoints(distorted, expected, Identity(), cv::Mat(lens.coeffs).rowRange(0, 4),
                               cv::noArray(), cv::noArray(),
                               cv::TermCriteria(cv::TermCriteria::COUNT, 200, 0));
  for (std::size_t i = 0; i < distorted.size(); ++i) {
    const Eigen::Vector3d ray = lens.Undistort({distorted[i].x, distorted[i].y});
    ASSERT_GT(ray.z(), 0) << i;
    if (distorted[i] == cv::Point2d(0, 0)) {  // cv::fisheye gives NaN on the axis
      EXPECT_EQ(ray, Eigen::Vector3d(0, 0, 1));
      continue;
    }
    EXPECT_NEAR(ray.x() / ray.z(), expected[i].x, 1e-9) << i;
    EXPECT_NEAR(ray.y() / ray.z(), expected[i].y, 1e-9) << i;
  }
}

// cv::fisheye stops at 90°; the model itself does not: θd(θ) along the x axis at 100°.
TEST(Lens, FisheyeBeyondNinetyDegrees) {
  const LensDistortion lens = GoProFisheye();
  const double theta = 100 * M_PI / 180, t2 = theta * theta;
  const auto& k = lens.coeffs;
  const double theta_d =
      theta * (1 + k[0] * t2 + k[1] * t2 * t2 + k[2] * t2 * t2 * t2 + k[3] * t2 * t2 * t2 * t2);
  const Eigen::Vector2d d = lens.Distort({std::sin(theta), 0, std::cos(theta)});
  EXPECT_NEAR(d.x(), theta_d, 1e-12);
  EXPECT_NEAR(d.y(), 0, 1e-15);
  const Eigen::Vector3d ray = lens.Undistort(d);
  EXPECT_NEAR(std::atan2(ray.x(), ray.z()), theta, 1e-12);
}

TEST(Lens, BrownConradyDistortsLikeProjectPoints) {
  const LensDistortion lens = BarrelBrownConrady();
  const std::vector<cv::Point2d> undistorted = NormalizedGrid(0.9);
  std::vector<cv::Point3d> rays;
  for (const cv::Point2d& u : undistorted) rays.emplace_back(u.x, u.y, 1.0);
  std::vector<cv::Point2d> expected;
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), Identity(), cv::Mat(lens.coeffs),
                    expected);
  for (std::size_t i = 0; i < undistorted.size(); ++i) {
    const Eigen::Vector2d d = lens.Distort({rays[i].x, rays[i].y, rays[i].z});
    EXPECT_NEAR(d.x(), expected[i].x, 1e-12) << i;
    EXPECT_NEAR(d.y(), expected[i].y, 1e-12) << i;
  }
  EXPECT_FALSE(lens.Distort({0.1, 0.1, -1}).allFinite());  // behind the camera
}

TEST(Lens, BrownConradyUndistortsLikeUndistortPoints) {
  const LensDistortion lens = BarrelBrownConrady();
  const std::vector<cv::Point2d> distorted = NormalizedGrid(0.6);
  std::vector<cv::Point2d> expected;
  cv::undistortPoints(distorted, expected, Identity(), cv::Mat(lens.coeffs), cv::noArray(),
                      cv::noArray(), cv::TermCriteria(cv::TermCriteria::COUNT, 500, 0));
  for (std::size_t i = 0; i < distorted.size(); ++i) {
    const Eigen::Vector3d ray = lens.Undistort({distorted[i].x, distorted[i].y});
    ASSERT_TRUE(ray.allFinite()) << i;
    EXPECT_NEAR(ray.x() / ray.z(), expected[i].x, 1e-9) << i;
    EXPECT_NEAR(ray.y() / ray.z(), expected[i].y, 1e-9) << i;
  }
}

TEST(Lens, PinholeIsTheIdentity) {
  const LensDistortion lens;
  EXPECT_TRUE(lens.is_pinhole());
  EXPECT_EQ(lens.Distort({0.3, -0.2, 2.0}), Eigen::Vector2d(0.15, -0.1));
  EXPECT_EQ(lens.Undistort({0.15, -0.1}), Eigen::Vector3d(0.15, -0.1, 1.0));
}

// Past the radius where θd stops growing there is no inverse: NaN, not a wrong ray.
TEST(Lens, FoldedFisheyeHasNoInverse) {
  LensDistortion lens;
  lens.model = LensModel::kFisheye;
  lens.coeffs = {-0.3, 0, 0, 0, 0};  // θd' = 1 - 0.9 θ² = 0 at θ = 1.054: θd at most 0.70
  EXPECT_TRUE(lens.Undistort({0.6, 0}).allFinite());
  EXPECT_FALSE(lens.Undistort({0.75, 0}).allFinite());
}

TEST(Lens, ModelNames) {
  EXPECT_EQ(ParseLensModel("opencv_fisheye"), LensModel::kFisheye);
  EXPECT_EQ(ParseLensModel("fisheye"), LensModel::kFisheye);
  EXPECT_EQ(ParseLensModel("opencv_standard"), LensModel::kBrownConrady);
  EXPECT_EQ(ParseLensModel(LensModelName(LensModel::kBrownConrady)), LensModel::kBrownConrady);
  EXPECT_THROW(ParseLensModel("poly3"), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
