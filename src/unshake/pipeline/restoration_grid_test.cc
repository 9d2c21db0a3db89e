// The grid the photo pipeline restores on (PhotoRestorationField): coarser than the kernel
// grid, and where the tiles alone restore, as coarse as the motion's variation allows within
// six blur lengths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/testing/cameras.h"
#include "unshake/testing/kernels.h"
#include "unshake/testing/motions.h"

namespace unshake {
namespace {

constexpr int64_t kMs = 1000000;

using testing::ConstantRate;

PhotoOptions Options(const Camera& camera) {
  PhotoOptions o;
  o.camera = camera;
  o.exposure = testing::MakeExposure(100 * kMs, 40 * kMs, camera.readout_ns);
  return o;
}

// The kernel field of `motion` and the grid the photo pipeline restores it on.
struct Grids {
  KernelField field, restore;
};
Grids GridsOf(const CameraMotion& motion, const PhotoOptions& o) {
  KernelField field = BuildKernelField(motion, o.camera, o.exposure, o.kernels);
  KernelField restore = PhotoRestorationField(motion, field, o);
  return {std::move(field), std::move(restore)};
}

// The largest difference between neighbouring tiles' trajectories, px.
double WorstNeighbourDifference(const CameraMotion& motion, const PhotoOptions& o,
                                const KernelField& field) {
  double worst = 0;
  auto compare = [&](Eigen::Vector2d p, Eigen::Vector2d q) {
    const Trajectory a = PixelTrajectory(motion, o.camera, o.exposure, p, 64);
    const Trajectory b = PixelTrajectory(motion, o.camera, o.exposure, q, 64);
    for (std::size_t i = 0; i < a.displacement_px.size(); ++i) {
      worst = std::max(worst, (a.displacement_px[i] - b.displacement_px[i]).norm());
    }
  };
  for (int ty = 0; ty < field.tiles_y(); ++ty) {
    for (int tx = 0; tx < field.tiles_x(); ++tx) {
      if (tx + 1 < field.tiles_x()) compare(field.TileCentre(tx, ty), field.TileCentre(tx + 1, ty));
      if (ty + 1 < field.tiles_y()) compare(field.TileCentre(tx, ty), field.TileCentre(tx, ty + 1));
    }
  }
  return worst;
}

TEST(RestorationGrid, LargePhotoTilesFollowTheMotionsVariationWithinSixBlurs) {
  // 6 MP, a ~60 px pan with a little roll and a 20 ms rolling shutter: the kernels vary slowly.
  const Camera camera = testing::CentredCamera(3000, 2000, 2700, 0.02);
  const CameraMotion motion = ConstantRate({0.25, 0.45, 0.1});
  const PhotoOptions o = Options(camera);
  const auto [field, restore] = GridsOf(motion, o);
  const double blur = PredictedBlurPx(field);
  ASSERT_GT(blur, 40);
  const double tile_x = static_cast<double>(camera.width) / restore.tiles_x();
  const double tile_y = static_cast<double>(camera.height) / restore.tiles_y();
  // Coarser than the count rule alone (at most ~400 tiles) ...
  EXPECT_LT(restore.size(), 400 / 2);
  EXPECT_GT(std::min(tile_x, tile_y), RestorationTilePx(field));
  // ... but within six blur lengths, and neighbours within a tenth of the blur's length (the
  // probes the grid is chosen from sit 9 per axis: allow 10% over).
  EXPECT_LE(std::max(tile_x, tile_y), 6 * blur + 1);
  EXPECT_LE(WorstNeighbourDifference(motion, o, restore), 1.1 * 0.1 * blur);
  EXPECT_GT(WorstNeighbourDifference(motion, o, restore), 1.0);  // coarser than the kernel grid
}

TEST(RestorationGrid, FastVaryingMotionKeepsFinerTiles) {
  // The same pan with a strong roll: the variation, not the six blur lengths, limits the tiles.
  const Camera camera = testing::CentredCamera(3000, 2000, 2700, 0.02);
  const CameraMotion slow = ConstantRate({0.25, 0.45, 0.1});
  const CameraMotion fast = ConstantRate({0.25, 0.45, 1.2});
  const PhotoOptions o = Options(camera);
  const auto [slow_field, slow_restore] = GridsOf(slow, o);
  const auto [fast_field, fast_restore] = GridsOf(fast, o);
  EXPECT_GT(fast_restore.size(), slow_restore.size());
  EXPECT_LE(WorstNeighbourDifference(fast, o, fast_restore),
            1.1 * 0.1 * PredictedBlurPx(fast_field));
}

TEST(RestorationGrid, SmallPhotoOnTheExactModelKeepsItsTiles) {
  // 0.25 MP: the exact model refines the tiles, and 48 px tiles measured best there.
  const Camera camera = testing::CentredCamera(600, 400, 540, 0.02);
  const CameraMotion motion = ConstantRate({0.25, 0.45, 0.1});
  const PhotoOptions o = Options(camera);
  const auto [field, restore] = GridsOf(motion, o);
  const int tile = RestorationTilePx(field);
  EXPECT_EQ(restore.tiles_x(), std::min(field.tiles_x(), camera.width / tile));
  EXPECT_EQ(restore.tiles_y(), std::min(field.tiles_y(), camera.height / tile));
}

}  // namespace
}  // namespace unshake
