// The blur of every part of the frame: one PSF per tile of a regular grid, each rasterized
// from the trajectory of its tile's centre. Restoration blends neighbouring tiles smoothly.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "unshake/kernel/trajectory.h"

namespace unshake {

struct KernelFieldOptions {
  // The grid is chosen so that the trajectories of neighbouring tile centres differ by at most
  // this much at any time of the exposure.
  double max_neighbour_difference_px = 1.0;
  double max_sample_step_px = 0.25;
  int min_tile_px = 16;  // finer grids than this are not useful
  // Tiles no larger than this, however little the motion varies (0: no limit); min_tile_px
  // wins where the two disagree.
  int max_tile_px = 0;
  int max_tiles_per_axis = 64;
  // Forces a grid (0 = choose from the motion).
  int tiles_x = 0, tiles_y = 0;

  void Validate() const;
};

class KernelField {
 public:
  KernelField() = default;
  // A grid of `tiles_x` x `tiles_y` kernels over a width x height image, row-major.
  KernelField(int width, int height, int tiles_x, int tiles_y, std::vector<cv::Mat> kernels);
  // One kernel for the whole image.
  static KernelField Uniform(int width, int height, cv::Mat kernel);

  int width() const { return width_; }
  int height() const { return height_; }
  int tiles_x() const { return tiles_x_; }
  int tiles_y() const { return tiles_y_; }
  int size() const { return tiles_x_ * tiles_y_; }
  const cv::Mat& kernel(int tx, int ty) const { return kernels_[ty * tiles_x_ + tx]; }
  const std::vector<cv::Mat>& kernels() const { return kernels_; }
  // The pixel rectangle of tile (tx, ty) and its centre.
  cv::Rect TileRect(int tx, int ty) const;
  Eigen::Vector2d TileCentre(int tx, int ty) const;
  // Every tile holds the same kernel (so tiles restore it exactly).
  bool IsUniform() const;
  // The largest kernel half-size over all tiles, in x and in y.
  int MaxRadiusX() const;
  int MaxRadiusY() const;

 private:
  int width_ = 0, height_ = 0, tiles_x_ = 0, tiles_y_ = 0;
  std::vector<cv::Mat> kernels_;
};

// Builds the field of an exposure from the camera motion.
KernelField BuildKernelField(const CameraMotion& motion, const Camera& camera,
                             const Exposure& exposure, const KernelFieldOptions& options = {});

// The grid BuildKernelField would choose (tiles_x, tiles_y).
cv::Size ChooseTileGrid(const CameraMotion& motion, const Camera& camera, const Exposure& exposure,
                        const KernelFieldOptions& options);

}  // namespace unshake
