#include "unshake/kernel/kernel_field.h"

#include <gtest/gtest.h>

#include <cmath>

#include "unshake/kernel/blur_limits.h"
#include "unshake/kernel/psf.h"
#include "unshake/testing/cameras.h"
#include "unshake/testing/kernels.h"
#include "unshake/testing/motions.h"
#include "unshake/util/memory_budget.h"

namespace unshake {
namespace {

constexpr int64_t kMs = 1000000;

Camera TestCamera() { return testing::CentredCamera(640, 480, 500); }

using testing::ConstantRate;

using testing::MakeExposure;
using testing::SupportWidth;

TEST(KernelField, ZeroMotionIsADelta) {
  const Camera cam = TestCamera();
  const KernelField field =
      BuildKernelField(ConstantRate({0, 0, 0}), cam, MakeExposure(100 * kMs, 50 * kMs));
  EXPECT_EQ(field.size(), 1);
  const cv::Mat& k = field.kernel(0, 0);
  EXPECT_NEAR(k.at<float>(k.rows / 2, k.cols / 2), 1.0f, 1e-6);
  EXPECT_NEAR(cv::sum(k)[0], 1.0, 1e-6);
}

// A yaw rate ω about the camera's y axis moves the image horizontally at fx·ω px/s near the
// centre: a horizontal line of length fx·ω·T, centred (not re-centred) on the reference time.
TEST(KernelField, ConstantYawIsAHorizontalLineOfKnownLength) {
  const Camera cam = TestCamera();
  const double omega = 0.6, exposure_s = 0.08;  // 500 · 0.6 · 0.08 = 24 px
  const Exposure e = MakeExposure(100 * kMs, static_cast<int64_t>(exposure_s * 1e9));
  const CameraMotion motion = ConstantRate({0, omega, 0});
  const Trajectory path = DenseTrajectory(motion, cam, e, {cam.cx, cam.cy});
  const cv::Mat k = RasterizePsf(path);
  ASSERT_EQ(k.rows % 2, 1);
  // Extreme displacements span fx·ω·T minus one sample spacing; splatting adds one pixel.
  const double expected = cam.fx * omega * exposure_s;
  const Eigen::Vector2d d0 = path.displacement_px.front(), d1 = path.displacement_px.back();
  EXPECT_NEAR((d1 - d0).norm(), expected, 0.5);
  EXPECT_NEAR(SupportWidth(k), expected, 1.5);
  // Rows: all mass on the centre row (a pure horizontal line through the centre).
  cv::Mat row_mass;
  cv::reduce(k, row_mass, 1, cv::REDUCE_SUM);
  EXPECT_GT(row_mass.at<float>(k.rows / 2, 0), 0.99f);
  // Symmetric about the reference time: centroid at the centre pixel.
  EXPECT_NEAR(KernelCentroid(k).x(), 0.0, 0.05);
  EXPECT_NEAR(KernelCentroid(k).y(), 0.0, 0.05);
  // Direction: positive yaw turns the camera to +x, so scene points move to -x in the image and
  // the latent point seen late lies at larger x: d = p - q goes from + to -.
  EXPECT_GT(d0.x(), 0);
  EXPECT_LT(d1.x(), 0);
}

// With a rolling shutter and a constant pan, row y starts y/(H-1)·readout later, so relative to
// the middle row its kernel is shifted by fx·ω·(y/(H-1) - 1/2)·readout.
TEST(KernelField, RollingShutterShiftsRowsAsPredicted) {
  const Camera cam = TestCamera();
  const double omega = 0.5, readout_s = 0.03;
  const Exposure e = MakeExposure(100 * kMs, 20 * kMs, static_cast<int64_t>(readout_s * 1e9));
  const CameraMotion motion = ConstantRate({0, omega, 0});
  for (double y : {0.0, 120.0, 239.5, 479.0}) {
    const cv::Mat k = RasterizePsf(DenseTrajectory(motion, cam, e, {cam.cx, y}));
    const double expected = -cam.fx * omega * (y / (cam.height - 1) - 0.5) * readout_s;
    // Small-angle projection: allow for the tangent's curvature at this field angle.
    EXPECT_NEAR(KernelCentroid(k).x(), expected, 0.1) << "row " << y;
  }
}

TEST(KernelField, GridKeepsNeighboursWithinTolerance) {
  const Camera cam = TestCamera();
  // Roll about the optical axis: blur grows with distance from the centre.
  const CameraMotion motion = ConstantRate({0.05, 0.1, 1.5});
  const Exposure e = MakeExposure(100 * kMs, 60 * kMs, 10 * kMs);
  const KernelField field = BuildKernelField(motion, cam, e);
  EXPECT_GT(field.size(), 4);
  double worst = 0;
  for (int ty = 0; ty < field.tiles_y(); ++ty) {
    for (int tx = 0; tx + 1 < field.tiles_x(); ++tx) {
      const Trajectory a = PixelTrajectory(motion, cam, e, field.TileCentre(tx, ty), 64);
      const Trajectory b = PixelTrajectory(motion, cam, e, field.TileCentre(tx + 1, ty), 64);
      for (std::size_t i = 0; i < a.displacement_px.size(); ++i) {
        worst = std::max(worst, (a.displacement_px[i] - b.displacement_px[i]).norm());
      }
    }
  }
  EXPECT_LE(worst, 1.05);
  for (const cv::Mat& k : field.kernels()) {
    EXPECT_EQ(k.rows % 2, 1);
    EXPECT_NEAR(cv::sum(k)[0], 1.0, 1e-5);
  }
}

TEST(KernelField, MaxTileCapsTilesWhereTheMotionBarelyVaries) {
  const Camera cam = TestCamera();
  const CameraMotion motion = ConstantRate({0, 0.3, 0});  // a pan: nearly the same everywhere
  const Exposure e = MakeExposure(100 * kMs, 20 * kMs);
  KernelFieldOptions o;
  const KernelField free = BuildKernelField(motion, cam, e, o);
  o.max_tile_px = 100;
  const KernelField capped = BuildKernelField(motion, cam, e, o);
  EXPECT_LT(free.tiles_x(), 640 / 100);
  EXPECT_EQ(capped.tiles_x(), 7);  // ceil(640 / 100)
  EXPECT_EQ(capped.tiles_y(), 5);  // ceil(480 / 100)
  o.min_tile_px = 200;             // the floor wins over the cap
  const KernelField floored = BuildKernelField(motion, cam, e, o);
  EXPECT_EQ(floored.tiles_x(), 3);
  EXPECT_EQ(floored.tiles_y(), 2);
}

// A long blur that varies fast asks for more kernels than the memory budget's share holds: the
// automatic grid is coarsened to fit instead of refusing the photo (the real Shield tablet
// capture with its lens swing: 64×64 tiles of 185 px, 2.2 GB, were refused); a grid the caller
// forces is still refused.
TEST(KernelField, GridOverTheMemoryShareIsCoarsenedToFit) {
  const Camera cam = testing::CentredCamera(1280, 960, 1000);
  const CameraMotion motion = ConstantRate({0.3, 0.3, 4.0});  // a fast roll: ~190 px at corners
  const Exposure e = MakeExposure(100 * kMs, 60 * kMs, 10 * kMs);
  const KernelField fine = BuildKernelField(motion, cam, e);
  const double before = MemoryBudgetBytes();
  SetMemoryBudgetBytes(0.25e9);
  const KernelField coarse = BuildKernelField(motion, cam, e);
  double bytes = 0;
  for (const cv::Mat& k : coarse.kernels()) bytes += k.total() * sizeof(float);
  EXPECT_LT(coarse.size(), fine.size() / 4) << fine.tiles_x() << "x" << fine.tiles_y();
  EXPECT_GT(coarse.size(), 16);
  EXPECT_LE(bytes, kKernelFieldBudgetShare * MemoryBudgetBytes());
  KernelFieldOptions forced;
  forced.tiles_x = fine.tiles_x();
  forced.tiles_y = fine.tiles_y();
  EXPECT_THROW(BuildKernelField(motion, cam, e, forced), std::invalid_argument);
  SetMemoryBudgetBytes(before);
}

TEST(KernelField, SampleSpacingIsAtMostAQuarterPixel) {
  const Camera cam = TestCamera();
  const Exposure e = MakeExposure(100 * kMs, 100 * kMs);
  const Trajectory path = DenseTrajectory(ConstantRate({0.2, 2.0, 0.3}), cam, e, {10, 10});
  EXPECT_GT(path.MaxExtentPx(), 40);
  EXPECT_LE(path.MaxStepPx(), 0.25);
}

}  // namespace
}  // namespace unshake
