#include "unshake/kernel/kernel_field.h"

#include <algorithm>
#include <cmath>
#include <exception>

#include "unshake/kernel/blur_limits.h"
#include "unshake/kernel/psf.h"
#include "unshake/util/errors.h"

namespace unshake {

void KernelFieldOptions::Validate() const {
  Require(max_neighbour_difference_px > 0, "kernel field: neighbour difference must be positive");
  Require(max_sample_step_px > 0 && max_sample_step_px <= 0.5,
          "kernel field: sample step must be in (0, 0.5] px");
  Require(min_tile_px >= 1 && max_tiles_per_axis >= 1 && max_tile_px >= 0,
          "kernel field: bad tile limits");
  Require(tiles_x >= 0 && tiles_y >= 0, "kernel field: tile counts must not be negative");
}

KernelField::KernelField(int width, int height, int tiles_x, int tiles_y,
                         std::vector<cv::Mat> kernels)
    : width_(width),
      height_(height),
      tiles_x_(tiles_x),
      tiles_y_(tiles_y),
      kernels_(std::move(kernels)) {
  Require(width > 0 && height > 0 && tiles_x > 0 && tiles_y > 0,
          "kernel field: sizes must be positive");
  Require(tiles_x <= width && tiles_y <= height, "kernel field: more tiles than pixels");
  Require(static_cast<int>(kernels_.size()) == tiles_x * tiles_y,
          "kernel field: one kernel per tile");
  for (const cv::Mat& k : kernels_) {
    Require(k.type() == CV_32FC1 && k.rows % 2 == 1 && k.cols % 2 == 1,
            "kernel field: kernels must be odd-sized CV_32FC1");
  }
}

KernelField KernelField::Uniform(int width, int height, cv::Mat kernel) {
  return KernelField(width, height, 1, 1, {std::move(kernel)});
}

cv::Rect KernelField::TileRect(int tx, int ty) const {
  const int x0 = static_cast<int>(static_cast<int64_t>(tx) * width_ / tiles_x_);
  const int x1 = static_cast<int>(static_cast<int64_t>(tx + 1) * width_ / tiles_x_);
  const int y0 = static_cast<int>(static_cast<int64_t>(ty) * height_ / tiles_y_);
  const int y1 = static_cast<int>(static_cast<int64_t>(ty + 1) * height_ / tiles_y_);
  return {x0, y0, x1 - x0, y1 - y0};
}

Eigen::Vector2d KernelField::TileCentre(int tx, int ty) const {
  const cv::Rect r = TileRect(tx, ty);
  return {r.x + (r.width - 1) / 2.0, r.y + (r.height - 1) / 2.0};
}

bool KernelField::IsUniform() const {
  for (const cv::Mat& k : kernels_) {
    if (k.size() != kernels_.front().size() || cv::norm(k, kernels_.front(), cv::NORM_INF) > 0) {
      return false;
    }
  }
  return true;
}

int KernelField::MaxRadiusX() const {
  int r = 0;
  for (const cv::Mat& k : kernels_) r = std::max(r, k.cols / 2);
  return r;
}

int KernelField::MaxRadiusY() const {
  int r = 0;
  for (const cv::Mat& k : kernels_) r = std::max(r, k.rows / 2);
  return r;
}

// The largest difference between two trajectories at the same time.
static double TrajectoryDistance(const Trajectory& a, const Trajectory& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.displacement_px.size(); ++i) {
    d = std::max(d, (a.displacement_px[i] - b.displacement_px[i]).norm());
  }
  return d;
}

cv::Size ChooseTileGrid(const CameraMotion& motion, const Camera& camera, const Exposure& exposure,
                        const KernelFieldOptions& options) {
  options.Validate();
  // Probe a grid of points; the largest trajectory difference per pixel of separation,
  // along x and along y, sets how many tiles keep neighbours within the tolerance.
  constexpr int kProbes = 9, kSamples = 64;
  std::vector<Trajectory> probes(kProbes * kProbes);
  const double sx = (camera.width - 1.0) / (kProbes - 1),
               sy = (camera.height - 1.0) / (kProbes - 1);
  for (int j = 0; j < kProbes; ++j) {
    for (int i = 0; i < kProbes; ++i) {
      probes[j * kProbes + i] =
          PixelTrajectory(motion, camera, exposure, {i * sx, j * sy}, kSamples);
    }
  }
  // The blur's size bounds every allocation below: check it before any kernel is made.
  double extent_px = 0;
  for (const Trajectory& probe : probes) {
    RequireBlurWithinLimits(probe);
    extent_px = std::max(extent_px, probe.MaxExtentPx());
  }
  double gx = 0, gy = 0;  // px of trajectory difference per px of image
  for (int j = 0; j < kProbes; ++j) {
    for (int i = 0; i < kProbes; ++i) {
      if (i + 1 < kProbes && sx > 0) {
        gx = std::max(
            gx, TrajectoryDistance(probes[j * kProbes + i], probes[j * kProbes + i + 1]) / sx);
      }
      if (j + 1 < kProbes && sy > 0) {
        gy = std::max(
            gy, TrajectoryDistance(probes[j * kProbes + i], probes[(j + 1) * kProbes + i]) / sy);
      }
    }
  }
  auto count = [&](double gradient, int extent, int forced) {
    if (forced > 0) return std::min(forced, extent);
    int needed =
        static_cast<int>(std::ceil(gradient * extent / options.max_neighbour_difference_px));
    if (options.max_tile_px > 0) {
      needed = std::max(needed, (extent + options.max_tile_px - 1) / options.max_tile_px);
    }
    const int by_size = std::max(1, extent / options.min_tile_px);
    return std::clamp(needed, 1, std::min(options.max_tiles_per_axis, by_size));
  };
  cv::Size grid(count(gx, camera.width, options.tiles_x),
                count(gy, camera.height, options.tiles_y));
  // A long blur that varies fast would ask for more kernels than memory holds: coarsen the
  // automatic grid to fit (neighbours then differ by more than max_neighbour_difference_px; the
  // restoration runs on its own grid of tiles at least half the kernel's size anyway).
  const double fit = KernelFieldTilesWithinBudget(extent_px);
  if (options.tiles_x <= 0 && options.tiles_y <= 0 && grid.area() > fit && fit >= 1) {
    const double scale = std::sqrt(fit / grid.area());
    grid = {std::max(1, static_cast<int>(grid.width * scale)),
            std::max(1, static_cast<int>(grid.height * scale))};
  }
  RequireKernelFieldWithinBudget(grid.area(), extent_px);
  return grid;
}

// The kernels of tile row `ty`: tiles of one row share their exposure window, so they share the
// warps of each sample time.
static void BuildKernelRow(const CameraMotion& motion, const Camera& camera,
                           const Exposure& exposure, const KernelFieldOptions& options,
                           const KernelField& layout, int ty, int tiles_x,
                           std::vector<cv::Mat>& kernels) {
  constexpr int kProbe = 64;
  const double y = layout.TileCentre(0, ty).y();
  const std::vector<RowWarp> probe = RowWarps(motion, camera, exposure, y, kProbe);
  // Each tile sees the scene at its own depth (translation only).
  auto inverse_depth = [&](int tx) {
    return WarpInverseDepth(motion, camera, layout.TileCentre(tx, ty));
  };
  double step = 0;
  for (int tx = 0; tx < tiles_x; ++tx) {
    step = std::max(
        step, WarpTrajectory(probe, layout.TileCentre(tx, ty), inverse_depth(tx)).MaxStepPx());
  }
  const int samples = DenseSampleCount(kProbe, step, options.max_sample_step_px);
  const std::vector<RowWarp> warps =
      samples == kProbe ? probe : RowWarps(motion, camera, exposure, y, samples);
  for (int tx = 0; tx < tiles_x; ++tx) {
    kernels[ty * tiles_x + tx] =
        RasterizePsf(WarpTrajectory(warps, layout.TileCentre(tx, ty), inverse_depth(tx)));
  }
}

KernelField BuildKernelField(const CameraMotion& motion, const Camera& camera,
                             const Exposure& exposure, const KernelFieldOptions& options) {
  camera.Validate();
  exposure.Validate();
  const cv::Size grid = ChooseTileGrid(motion, camera, exposure, options);
  std::vector<cv::Mat> kernels(grid.area());
  // Only the geometry is needed to place tile centres.
  const KernelField layout(camera.width, camera.height, grid.width, grid.height,
                           std::vector<cv::Mat>(grid.area(), cv::Mat::ones(1, 1, CV_32F)));
  // An exception must not leave an OpenMP region (it would abort): the first is kept and
  // rethrown after the loop.
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic)
  for (int ty = 0; ty < grid.height; ++ty) {
    try {
      BuildKernelRow(motion, camera, exposure, options, layout, ty, grid.width, kernels);
    } catch (...) {
#pragma omp critical(unshake_kernel_field_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  return KernelField(camera.width, camera.height, grid.width, grid.height, std::move(kernels));
}

}  // namespace unshake
