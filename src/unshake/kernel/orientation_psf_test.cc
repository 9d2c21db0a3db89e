#include "unshake/kernel/orientation_psf.h"

#include <gtest/gtest.h>

#include <cmath>

namespace unshake {
namespace {

// The kernel's covariance about its centre pixel, from its values.
Eigen::Matrix2d Covariance(const cv::Mat& k) {
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  const int m = k.rows / 2;
  for (int y = 0; y < k.rows; ++y) {
    for (int x = 0; x < k.cols; ++x) {
      const Eigen::Vector2d d(x - m, y - m);
      c += k.at<float>(y, x) * d * d.transpose();
    }
  }
  return c;
}

Camera TestCamera() {
  Camera c;
  c.width = 640, c.height = 480, c.fx = c.fy = 500, c.cx = 319.5, c.cy = 239.5;
  return c;
}

// A turn about the camera's y axis by θ moves the principal point by fx·tan θ along x
// (R world_from_cam: the view turns right, the scene moves left).
TEST(OrientationPsf, LineOfAPanIsFxTanTheta) {
  const Camera camera = TestCamera();
  const double theta = 0.02;
  const Eigen::Quaterniond start = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond end(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()));
  const Eigen::Vector2d line = OrientationLinePx(camera, start, end, {camera.cx, camera.cy});
  EXPECT_NEAR(line.x(), -camera.fx * std::tan(theta), 1e-6);
  EXPECT_NEAR(line.y(), 0, 1e-9);
}

// The kernel is the seed's Gaussian: variance γD along the line, γD/3 across, plus k_c's
// isotropic σ², up to the cut at 3σ and the pixel grid (measured well under 3%).
TEST(OrientationPsf, CovarianceIsTheSeedsModel) {
  OrientationPsfOptions o;
  o.gamma_px = 1.5;
  o.press_sigma_px = 0.7;
  const Eigen::Vector2d line(12, 5);  // D = 13 px
  const cv::Mat k = OrientationPsf(line, o);
  EXPECT_NEAR(cv::sum(k)[0], 1.0, 1e-5);
  const Eigen::Matrix2d c = Covariance(k);
  const Eigen::Vector2d along = line.normalized(), across(-along.y(), along.x());
  const double press = 0.7 * 0.7;
  EXPECT_NEAR(along.dot(c * along), 1.5 * 13 + press, 0.03 * (1.5 * 13));
  EXPECT_NEAR(across.dot(c * across), 1.5 * 13 / 3 + press, 0.03 * (1.5 * 13 / 3));
  EXPECT_NEAR(along.dot(c * across), 0, 0.05);
}

TEST(OrientationPsf, NoTurnGivesThePressAlone) {
  OrientationPsfOptions o;
  const KernelField field =
      OrientationKernelField(TestCamera(), Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity(), o);
  ASSERT_EQ(field.size(), o.tiles_x * o.tiles_y);
  const Eigen::Matrix2d c = Covariance(field.kernel(3, 2));
  EXPECT_NEAR(c(0, 0), 0.25, 0.05);
  EXPECT_NEAR(c(1, 1), 0.25, 0.05);
}

// A roll about the optical axis moves the corners tangentially and the centre not at all.
TEST(OrientationPsf, RollMovesCornersNotTheCentre) {
  const Camera camera = TestCamera();
  const Eigen::Quaterniond end(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector2d centre(camera.cx, camera.cy), corner(0, 0);
  EXPECT_LT(OrientationLinePx(camera, Eigen::Quaterniond::Identity(), end, centre).norm(), 1e-9);
  const Eigen::Vector2d at_corner = OrientationLinePx(camera, Eigen::Quaterniond::Identity(), end, corner);
  const Eigen::Vector2d radius = corner - centre;
  EXPECT_NEAR(at_corner.norm(), 0.01 * radius.norm(), 0.02 * 0.01 * radius.norm());
  EXPECT_NEAR(at_corner.normalized().dot(radius.normalized()), 0, 0.01);
}

TEST(OrientationPsf, RefusesAbsurdInput) {
  OrientationPsfOptions o;
  EXPECT_THROW(OrientationPsf({NAN, 0}, o), std::invalid_argument);
  EXPECT_THROW(OrientationPsf({1e7, 0}, o), std::invalid_argument);
  o.gamma_px = -1;
  EXPECT_THROW(OrientationPsf({3, 0}, o), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
