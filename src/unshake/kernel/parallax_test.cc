// Kernels with camera translation (docs/translation.md): against geometry written out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "unshake/kernel/kernel_field.h"
#include "unshake/kernel/psf.h"
#include "unshake/testing/cameras.h"
#include "unshake/testing/kernels.h"

namespace unshake {
namespace {

constexpr int64_t kMs = 1000000;

CameraMotion ConstantRate(const Eigen::Vector3d& rate) {
  return CameraMotion({0, 1000 * kMs}, {rate, rate});
}

using testing::MakeExposure;
using testing::SupportWidth;

// Sliding sideways at v in front of a wall at depth Z: the image slides by fx·v/Z px/s, the
// same everywhere, so the kernel is a horizontal line of length fx·v·T/Z.
TEST(Parallax, ConstantVelocityAlongXIsAHorizontalLineOfLengthFxVTOverZ) {
  const Camera cam = testing::CentredCamera(640, 480, 500);
  const double v = 0.2, depth = 0.5, exposure_s = 0.1;  // 500 · 0.2 · 0.1 / 0.5 = 20 px
  const Eigen::Vector3d velocity(v, 0, 0);
  CameraMotion motion = ConstantRate({0, 0, 0});
  motion.SetTranslation(CameraTranslation::FromSamples({0, 1000 * kMs}, {0 * velocity, velocity},
                                                       {velocity, velocity}),
                        SceneDepth::Constant(depth));
  const Exposure e = MakeExposure(100 * kMs, SecondsToNs(exposure_s));
  const double expected = cam.fx * v * exposure_s / depth;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(cam.cx, cam.cy), Eigen::Vector2d(30, 400)}) {
    const Trajectory path = DenseTrajectory(motion, cam, e, p);
    const Eigen::Vector2d d0 = path.displacement_px.front(), d1 = path.displacement_px.back();
    // The extreme samples are half a sample spacing inside the window's ends.
    const double spacing = expected / path.displacement_px.size();
    EXPECT_NEAR((d1 - d0).norm() + spacing, expected, 0.5) << p.transpose();
    EXPECT_NEAR(d1.y() - d0.y(), 0.0, 1e-9);
    // Moving right, the scene moves left: the latent point seen late lies further right.
    EXPECT_GT(d0.x(), 0);
    EXPECT_LT(d1.x(), 0);
    const cv::Mat k = RasterizePsf(path);
    EXPECT_NEAR(SupportWidth(k), expected, 1.5);
    EXPECT_NEAR(KernelCentroid(k).x(), 0.0, 0.05);
  }
  // And the field is one kernel: a uniform slide needs no grid.
  EXPECT_EQ(BuildKernelField(motion, cam, e).size(), 1);
}

// Ray casting with the camera pose written out: the lens swings on a circle about a pivot d
// behind it (yaw θ: lens at (d sin θ, 0, d cos θ - d), axes turned by θ), and each pixel's ray
// meets the wall z = Z of the reference camera; that point projected into the reference camera
// is the latent point q. The kernel code (rotation + the derived translation) must agree.
TEST(Parallax, RotationAboutAnOffCentrePointEqualsRotationPlusItsTranslation) {
  const Camera cam = testing::CentredCamera(640, 480, 500);
  const double omega = 0.5, d = 0.3, depth = 0.6;
  CameraMotion motion = ConstantRate({0, omega, 0});
  motion.SetTranslation(CameraTranslation::AboutPivot({0, 0, -d}), SceneDepth::Constant(depth));
  const Exposure e = MakeExposure(100 * kMs, 80 * kMs);
  const int64_t ref = e.reference_ns();
  const int samples = 32;
  const Eigen::Matrix3d K_inv = cam.K().inverse();
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(cam.cx, cam.cy), Eigen::Vector2d(40, 30), Eigen::Vector2d(600, 420)}) {
    const Trajectory path = PixelTrajectory(motion, cam, e, p, samples);
    for (int j = 0; j < samples; ++j) {
      const int64_t t = e.start_ns + std::llround((j + 0.5) / samples * e.duration_ns);
      const double theta = omega * (t - ref) * 1e-9;
      const Eigen::Matrix3d turn = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()).matrix();
      const Eigen::Vector3d lens(d * std::sin(theta), 0, d * std::cos(theta) - d);
      const Eigen::Vector3d ray = turn * (K_inv * Eigen::Vector3d(p.x(), p.y(), 1));
      const Eigen::Vector3d wall = lens + (depth - lens.z()) / ray.z() * ray;
      const Eigen::Vector2d q(cam.fx * wall.x() / wall.z() + cam.cx,
                              cam.fy * wall.y() / wall.z() + cam.cy);
      EXPECT_LT((path.displacement_px[j] - (p - q)).norm(), 1e-6) << p.transpose() << " " << j;
    }
  }
  // Near the centre the pivot lengthens the yaw's line by the factor 1 + d/Z.
  const Trajectory centre = DenseTrajectory(motion, cam, e, {cam.cx, cam.cy});
  const double rotation_only = cam.fx * omega * 0.08;
  const double length = (centre.displacement_px.back() - centre.displacement_px.front()).norm();
  EXPECT_NEAR(length / rotation_only, 1 + d / depth, 0.02);
}

bool Identical(const KernelField& a, const KernelField& b) {
  if (a.tiles_x() != b.tiles_x() || a.tiles_y() != b.tiles_y()) return false;
  for (int i = 0; i < a.size(); ++i) {
    const cv::Mat &x = a.kernels()[i], &y = b.kernels()[i];
    if (x.size() != y.size() || std::memcmp(x.data, y.data, x.total() * x.elemSize()) != 0) {
      return false;
    }
  }
  return true;
}

TEST(Parallax, AFarSceneLeavesTheKernelsBitIdentical) {
  const Camera cam = testing::CentredCamera(640, 480, 500, 0.02);
  const Exposure e = MakeExposure(100 * kMs, 60 * kMs, 20 * kMs);
  const CameraMotion plain = ConstantRate({0.4, -0.9, 0.6});
  const KernelField reference = BuildKernelField(plain, cam, e);
  CameraMotion far = plain;
  far.SetTranslation(CameraTranslation::AboutPivot({0.05, 0.1, -0.25}), SceneDepth());
  EXPECT_TRUE(Identical(BuildKernelField(far, cam, e), reference));
  CameraMotion still = plain;  // a depth but no translation
  still.SetTranslation(CameraTranslation(), SceneDepth::Constant(0.3));
  EXPECT_TRUE(Identical(BuildKernelField(still, cam, e), reference));
  // ... and a near scene does change them (so the comparison can fail).
  CameraMotion near = plain;
  near.SetTranslation(CameraTranslation::AboutPivot({0.05, 0.1, -0.25}), SceneDepth::Constant(0.3));
  EXPECT_FALSE(Identical(BuildKernelField(near, cam, e), reference));
}

// With a depth grid, tiles in front of the near part of the scene blur more, and each tile's
// kernel is its centre's own trajectory at its own depth.
TEST(Parallax, ADepthGridGivesEachTileItsOwnDepth) {
  const Camera cam = testing::CentredCamera(640, 480, 500);
  const Eigen::Vector3d velocity(0.1, 0, 0);
  CameraMotion motion = ConstantRate({0, 0, 0});
  // Left half of the scene at 0.25 m, right half at 1 m.
  motion.SetTranslation(CameraTranslation::FromSamples({0, 1000 * kMs}, {0 * velocity, velocity},
                                                       {velocity, velocity}),
                        SceneDepth::Grid(2, 1, {0.25, 1.0}));
  const Exposure e = MakeExposure(100 * kMs, 100 * kMs);
  const KernelField field = BuildKernelField(motion, cam, e);
  ASSERT_GT(field.tiles_x(), 2);
  const cv::Mat& left = field.kernel(0, field.tiles_y() / 2);
  const cv::Mat& right = field.kernel(field.tiles_x() - 1, field.tiles_y() / 2);
  EXPECT_NEAR(SupportWidth(left), cam.fx * 0.1 * 0.1 / 0.25, 1.5);  // 20 px
  EXPECT_NEAR(SupportWidth(right), cam.fx * 0.1 * 0.1 / 1.0, 1.5);  // 5 px
  for (int ty = 0; ty < field.tiles_y(); ++ty) {
    for (int tx = 0; tx < field.tiles_x(); ++tx) {
      const cv::Mat k = RasterizePsf(DenseTrajectory(motion, cam, e, field.TileCentre(tx, ty)));
      EXPECT_GT(KernelCorrelation(k, field.kernel(tx, ty)), 0.999) << tx << "," << ty;
    }
  }
}

}  // namespace
}  // namespace unshake
