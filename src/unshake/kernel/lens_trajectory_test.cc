// Trajectories through a distorting lens against an independent computation with OpenCV: the
// pixel undistorted by cv::fisheye::undistortPoints (cv::undistortPoints), turned by the
// analytic rotation of a constant rate, and projected by cv::fisheye::projectPoints
// (cv::projectPoints).
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <vector>

#include "unshake/kernel/kernel_field.h"
#include "unshake/kernel/psf.h"
#include "unshake/testing/kernels.h"
#include "unshake/testing/motions.h"

namespace unshake {
namespace {

constexpr int64_t kMs = 1000000;

// Gyroflow's GoPro HERO10 Black Wide profile (3840x2160), at a quarter of its size.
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
  return c.Scaled(0.25);
}

Camera BarrelCamera() {
  Camera c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 520;
  c.cx = 322.5;
  c.cy = 236.25;
  c.lens.model = LensModel::kBrownConrady;
  c.lens.coeffs = {-0.28, 0.09, 0.0012, -0.0007, -0.012};
  return c;
}

using testing::ConstantRate;

cv::Matx33d CvK(const Camera& c) { return {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1}; }

// The displacements p - q_j at the row's sample times (midpoints, as RowWarps takes them), with
// R(t_ref)ᵀ R(t_j) = exp([ω]× (t_j - t_ref)) for a constant rate ω.
Trajectory OpenCvTrajectory(const Camera& c, const Exposure& e, const Eigen::Vector3d& rate,
                            const Eigen::Vector2d& p, int samples) {
  const cv::Mat d = cv::Mat(c.lens.coeffs).rowRange(0, LensCoefficientCount(c.lens.model));
  const bool fisheye = c.lens.model == LensModel::kFisheye;
  const cv::TermCriteria exact(cv::TermCriteria::COUNT, 500, 0);
  std::vector<cv::Point2d> undistorted;
  const std::vector<cv::Point2d> pixel = {{p.x(), p.y()}};
  if (fisheye) {
    cv::fisheye::undistortPoints(pixel, undistorted, CvK(c), d, cv::noArray(), cv::noArray(),
                                 exact);
  } else {
    cv::undistortPoints(pixel, undistorted, CvK(c), d, cv::noArray(), cv::noArray(), exact);
  }
  const std::vector<cv::Point3d> ray = {{undistorted[0].x, undistorted[0].y, 1.0}};
  const int64_t row_start = e.RowStartNs(p.y(), c.height);
  Trajectory t;
  for (int j = 0; j < samples; ++j) {
    const double dt_s = (row_start + (j + 0.5) / samples * e.duration_ns - e.reference_ns()) * 1e-9;
    const cv::Vec3d rvec(rate.x() * dt_s, rate.y() * dt_s, rate.z() * dt_s);
    std::vector<cv::Point2d> q;
    if (fisheye) {
      cv::fisheye::projectPoints(ray, q, rvec, cv::Vec3d(0, 0, 0), CvK(c), d);
    } else {
      cv::projectPoints(ray, rvec, cv::Vec3d(0, 0, 0), CvK(c), d, q);
    }
    t.displacement_px.push_back(p - Eigen::Vector2d(q[0].x, q[0].y));
    t.weight.push_back(1.0);
  }
  return t;
}

double LargestDifferencePx(const Trajectory& a, const Trajectory& b) {
  double d = 0;
  for (std::size_t j = 0; j < a.displacement_px.size(); ++j) {
    d = std::max(d, (a.displacement_px[j] - b.displacement_px[j]).norm());
  }
  return d;
}

// Pitch, yaw and roll together, 1/30 s, a rolling shutter: at the corners, the centre and an
// edge the kernel field's trajectory is OpenCV's to 1e-5 px (measured: 4e-7 px, OpenCV's
// fisheye undistortion stops there; Brown–Conrady below agrees to 3e-13 px).
TEST(LensTrajectory, FisheyeMatchesCvFisheye) {
  const Camera c = GoProFisheye();
  const Eigen::Vector3d rate(0.4, 1.1, 0.6);
  const Exposure e = testing::MakeExposure(100 * kMs, 33 * kMs, 8 * kMs);
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0, 0), Eigen::Vector2d(c.width - 1.0, 0),
                                   Eigen::Vector2d(c.cx, c.cy), Eigen::Vector2d(5, c.cy + 100)}) {
    const Trajectory ours = PixelTrajectory(ConstantRate(rate), c, e, p, 64);
    const Trajectory theirs = OpenCvTrajectory(c, e, rate, p, 64);
    EXPECT_LT(LargestDifferencePx(ours, theirs), 1e-5) << p.transpose();
  }
}

TEST(LensTrajectory, BrownConradyMatchesProjectPoints) {
  const Camera c = BarrelCamera();
  const Eigen::Vector3d rate(-0.3, 0.8, 0.9);
  const Exposure e = testing::MakeExposure(100 * kMs, 40 * kMs, 20 * kMs);
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(c.width - 1.0, c.height - 1.0),
        Eigen::Vector2d(100, 300)}) {
    const Trajectory ours = PixelTrajectory(ConstantRate(rate), c, e, p, 64);
    const Trajectory theirs = OpenCvTrajectory(c, e, rate, p, 64);
    EXPECT_LT(LargestDifferencePx(ours, theirs), 1e-6) << p.transpose();
  }
}

// The kernel field's corner tile is the fisheye kernel, not the pinhole one: it correlates
// with the kernel of OpenCV's trajectory, its centroid sits where that one's does, and the
// pinhole camera of the same K gives a visibly longer kernel there (measured: 20.0 px against
// 12.0 px, correlation 0.58).
TEST(LensTrajectory, CornerTileIsTheFisheyeKernel) {
  const Camera fisheye = GoProFisheye();
  Camera pinhole = fisheye;
  pinhole.lens = LensDistortion();
  const Eigen::Vector3d rate(0.2, 0.9, 0.3);
  const Exposure e = testing::MakeExposure(100 * kMs, 25 * kMs);
  const CameraMotion motion = ConstantRate(rate);
  const KernelField field = BuildKernelField(motion, fisheye, e);
  ASSERT_GT(field.size(), 1);
  const Eigen::Vector2d corner = field.TileCentre(0, 0);
  const Trajectory theirs = OpenCvTrajectory(fisheye, e, rate, corner, 2048);
  const cv::Mat expected = RasterizePsf(theirs);
  const cv::Mat& k = field.kernel(0, 0);
  EXPECT_GT(KernelCorrelation(k, expected), 0.99);
  EXPECT_LT((KernelCentroid(k) - KernelCentroid(expected)).norm(), 0.1);
  const Trajectory pin = DenseTrajectory(motion, pinhole, e, corner);
  const Trajectory fish = DenseTrajectory(motion, fisheye, e, corner);
  EXPECT_GT(pin.SpanPx(), 1.3 * fish.SpanPx());
  EXPECT_LT(KernelCorrelation(RasterizePsf(pin), expected), 0.9);
}

// A pinhole camera's warps are plain matrices, as before lenses were modelled: the same
// trajectory to the last bit as a lens model with all coefficients 0 gives to rounding.
TEST(LensTrajectory, ZeroCoefficientsAreThePinhole) {
  const Camera pinhole = BarrelCamera();
  Camera flat = pinhole;
  flat.lens.coeffs = {0, 0, 0, 0, 0};
  Camera plain = pinhole;
  plain.lens = LensDistortion();
  const Exposure e = testing::MakeExposure(100 * kMs, 40 * kMs, 20 * kMs);
  const CameraMotion motion = ConstantRate({0.3, -0.7, 0.5});
  const Trajectory a = PixelTrajectory(motion, plain, e, {3, 470}, 64);
  const Trajectory b = PixelTrajectory(motion, flat, e, {3, 470}, 64);
  EXPECT_LT(LargestDifferencePx(a, b), 1e-9);
  EXPECT_EQ(RowWarps(motion, plain, e, 470, 4)[0].lens_camera, nullptr);
}

}  // namespace
}  // namespace unshake
