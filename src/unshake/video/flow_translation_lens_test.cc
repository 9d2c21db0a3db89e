// The flow a pure rotation gives through a fisheye lens is all rotation: ResidualVelocity must
// predict it through the lens and find no translation. The flow is made independently with
// cv::fisheye (undistortPoints, the analytic rotation of a constant rate, projectPoints).
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <vector>

#include "unshake/testing/kernels.h"
#include "unshake/testing/motions.h"
#include "unshake/video/flow_translation.h"

namespace unshake {
namespace {

constexpr int64_t kMs = 1000000;

// Gyroflow's GoPro HERO10 Black Wide profile (3840x2160) at 1/12 of its size.
Camera GoProFisheye() {
  Camera c;
  c.width = 3840;
  c.height = 2160;
  c.fx = 1796.3208206894308;
  c.fy = 1797.22277342282;
  c.cx = 1919.372365976781;
  c.cy = 1063.171593155705;
  c.lens.model = LensModel::kFisheye;
  c.lens.coeffs = {0.034213889574164644, 0.06767320765357862, -0.07408969996955275,
                   0.029944425249175583, 0};
  return c.Scaled(1.0 / 12);
}

using testing::ConstantRate;

// Where each pixel's scene point is `dt_s` later: R(t + dt)ᵀ R(t) = exp(-[ω]× dt).
cv::Mat FisheyeRotationFlow(const Camera& c, const Eigen::Vector3d& rate, double dt_s) {
  const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  const cv::Mat D = cv::Mat(c.lens.coeffs).rowRange(0, 4);
  std::vector<cv::Point2d> pixels, undistorted, moved;
  for (int y = 0; y < c.height; ++y) {
    for (int x = 0; x < c.width; ++x) pixels.emplace_back(x + 0.25, y + 0.25);  // off the axis
  }
  cv::fisheye::undistortPoints(pixels, undistorted, K, D, cv::noArray(), cv::noArray(),
                               cv::TermCriteria(cv::TermCriteria::COUNT, 200, 0));
  std::vector<cv::Point3d> rays;
  for (const cv::Point2d& u : undistorted) rays.emplace_back(u.x, u.y, 1.0);
  const cv::Vec3d rvec(-rate.x() * dt_s, -rate.y() * dt_s, -rate.z() * dt_s);
  cv::fisheye::projectPoints(rays, moved, rvec, cv::Vec3d(0, 0, 0), K, D);
  cv::Mat flow(c.height, c.width, CV_32FC2);
  for (int i = 0; i < c.height * c.width; ++i) {
    const cv::Point2d d = moved[i] - pixels[i];
    flow.at<cv::Vec2f>(i / c.width, i % c.width) = cv::Vec2f(d.x, d.y);
  }
  return flow;
}

TEST(FlowTranslationLens, RotationThroughAFisheyeIsNoTranslation) {
  const Camera fisheye = GoProFisheye();
  const Eigen::Vector3d rate(0.3, 1.2, 0.4);
  const Exposure self = testing::MakeExposure(100 * kMs, 10 * kMs);
  const Exposure neighbour = testing::MakeExposure(133 * kMs, 10 * kMs);
  const cv::Mat flow = FisheyeRotationFlow(fisheye, rate, 0.033);
  const cv::Mat trusted(flow.size(), CV_8U, cv::Scalar(1));
  const CameraMotion motion = ConstantRate(rate);
  const TranslationField through_lens =
      ResidualVelocity(flow, trusted, 1, motion, fisheye, self, neighbour, 4, 3);
  // Measured: at most 0.31 px/s, where the rotation itself moves the image ~180 px/s.
  for (const Eigen::Vector2d& v : through_lens.velocity_px_s) EXPECT_LT(v.norm(), 2.0) << v;
  // The same flow read through the pinhole of the same K leaves a large false translation
  // (measured: 134 px/s in the worst tile).
  Camera pinhole = fisheye;
  pinhole.lens = LensDistortion();
  const TranslationField through_pinhole =
      ResidualVelocity(flow, trusted, 1, motion, pinhole, self, neighbour, 4, 3);
  double largest_px_s = 0;
  for (const Eigen::Vector2d& v : through_pinhole.velocity_px_s) {
    largest_px_s = std::max(largest_px_s, v.norm());
  }
  EXPECT_GT(largest_px_s, 50.0);
}

}  // namespace
}  // namespace unshake
