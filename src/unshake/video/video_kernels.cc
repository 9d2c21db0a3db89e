#include "unshake/video/video_kernels.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "unshake/kernel/psf.h"
#include "unshake/util/errors.h"

namespace unshake {

cv::Size VideoTileGrid(const CameraMotion& rotation, const Camera& camera, const Exposure& exposure,
                       int tile_px) {
  Require(tile_px >= 8, "video: tiles must be at least 8 px");
  KernelFieldOptions options;
  options.min_tile_px = tile_px / 2;
  options.max_tiles_per_axis = 32;
  const cv::Size rotation_grid = ChooseTileGrid(rotation, camera, exposure, options);
  const int by_size_x = (camera.width + tile_px - 1) / tile_px;
  const int by_size_y = (camera.height + tile_px - 1) / tile_px;
  return {std::max(rotation_grid.width, by_size_x), std::max(rotation_grid.height, by_size_y)};
}

std::vector<Trajectory> VideoTrajectories(const CameraMotion& rotation, const Camera& camera,
                                          const Exposure& exposure, cv::Size grid,
                                          const TranslationField& translation,
                                          double max_extent_px) {
  const bool translating = !translation.velocity_px_s.empty();
  Require(!translating || (translation.tiles_x == grid.width && translation.tiles_y == grid.height),
          "video: the translation field is not on the kernel grid");
  // Tile centres as KernelField places them.
  const KernelField layout(camera.width, camera.height, grid.width, grid.height,
                           std::vector<cv::Mat>(grid.area(), cv::Mat::ones(1, 1, CV_32F)));
  const int64_t t_ref = exposure.reference_ns();
  constexpr double kMaxStepPx = 0.25;
  constexpr int kProbe = 32;
  std::vector<Trajectory> trajectories(grid.area());
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < grid.area(); ++i) {
    const int tx = i % grid.width, ty = i / grid.width;
    const Eigen::Vector2d p = layout.TileCentre(tx, ty);
    const Eigen::Vector2d v = translating ? translation.at(tx, ty) : Eigen::Vector2d::Zero();
    const double translation_px = v.norm() * exposure.duration_ns * 1e-9;
    const Trajectory probe = PixelTrajectory(rotation, camera, exposure, p, kProbe);
    // Beyond the limit, the probe itself is the answer: dense sampling would only cost memory.
    const double probe_extent = MaxExtentPx({probe}) + translation_px;
    if (!(probe_extent <= max_extent_px)) {
      trajectories[i] = probe;
      trajectories[i].displacement_px[0].x() = std::numeric_limits<double>::infinity();
      continue;
    }
    const double probe_step = probe.MaxStepPx() + translation_px / kProbe;
    const int samples = DenseSampleCount(kProbe, probe_step, kMaxStepPx);
    Trajectory t = PixelTrajectory(rotation, camera, exposure, p, samples);
    // The sample times RowWarps uses: midpoints of the row's window.
    const int64_t row_start = exposure.RowStartNs(p.y(), camera.height);
    for (int j = 0; j < samples; ++j) {
      const double t_s =
          (row_start - t_ref + (j + 0.5) / samples * static_cast<double>(exposure.duration_ns)) *
          1e-9;
      t.displacement_px[j] += v * t_s;
    }
    trajectories[i] = std::move(t);
  }
  return trajectories;
}

double MaxExtentPx(const std::vector<Trajectory>& trajectories) {
  double extent = 0;
  for (const Trajectory& t : trajectories) {
    for (const Eigen::Vector2d& d : t.displacement_px) {
      if (!d.allFinite()) return std::numeric_limits<double>::infinity();
    }
    extent = std::max(extent, t.MaxExtentPx());
  }
  return extent;
}

KernelField RasterizeVideoField(const Camera& camera, cv::Size grid,
                                const std::vector<Trajectory>& trajectories, double max_extent_px) {
  Require(static_cast<int>(trajectories.size()) == grid.area(), "video: one trajectory per tile");
  const double extent = MaxExtentPx(trajectories);
  Require(extent <= max_extent_px, "video: a kernel reaches " + std::to_string(extent) +
                                       " px, beyond the " + std::to_string(max_extent_px) +
                                       " px this frame can hold");
  std::vector<cv::Mat> kernels(grid.area());
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < grid.area(); ++i) kernels[i] = RasterizePsf(trajectories[i]);
  return KernelField(camera.width, camera.height, grid.width, grid.height, std::move(kernels));
}

KernelField BuildVideoKernelField(const CameraMotion& rotation, const Camera& camera,
                                  const Exposure& exposure, cv::Size grid,
                                  const TranslationField& translation) {
  const double max_extent_px = std::min(camera.width, camera.height);
  return RasterizeVideoField(
      camera, grid, VideoTrajectories(rotation, camera, exposure, grid, translation, max_extent_px),
      max_extent_px);
}

}  // namespace unshake
