#include "unshake/kernel/orientation_psf.h"

#include <cmath>
#include <vector>

#include "unshake/util/errors.h"

namespace unshake {
namespace {

// Kernels are cut at 3 σ along the widest axis; beyond this half-size the blur is not a
// hand's (the photo pipeline's own limits then apply).
constexpr int kMaxRadiusPx = 512;

}  // namespace

void OrientationPsfOptions::Validate() const {
  Require(std::isfinite(gamma_px) && gamma_px > 0 && gamma_px <= 100, "orientation PSF: gamma_px must be in (0, 100]");
  Require(std::isfinite(press_sigma_px) && press_sigma_px >= 0 && press_sigma_px <= 20,
          "orientation PSF: press_sigma_px must be in [0, 20]");
  Require(tiles_x >= 1 && tiles_x <= 64 && tiles_y >= 1 && tiles_y <= 64,
          "orientation PSF: tiles must be in [1, 64] per axis");
}

cv::Mat OrientationPsf(const Eigen::Vector2d& line_px, const OrientationPsfOptions& options) {
  options.Validate();
  Require(line_px.allFinite(), "orientation PSF: the line is not finite");
  const double length = line_px.norm();
  const Eigen::Vector2d along = length > 1e-9 ? Eigen::Vector2d(line_px / length) : Eigen::Vector2d::UnitX();
  const Eigen::Vector2d across(-along.y(), along.x());
  const double press = options.press_sigma_px * options.press_sigma_px;
  // The convolution of two Gaussians: their covariances add.
  const Eigen::Matrix2d covariance = options.gamma_px * length * along * along.transpose() +
                                     options.gamma_px * length / 3 * across * across.transpose() +
                                     press * Eigen::Matrix2d::Identity();
  const double half_trace = covariance.trace() / 2;
  const double widest = std::sqrt(half_trace + std::hypot((covariance(0, 0) - covariance(1, 1)) / 2, covariance(0, 1)));
  const int radius = static_cast<int>(std::ceil(3 * widest));
  Require(radius <= kMaxRadiusPx, "orientation PSF: the blur is wider than 1025 px");
  const int size = 2 * std::max(radius, 1) + 1;
  cv::Mat kernel(size, size, CV_32F);
  const Eigen::Matrix2d inverse = covariance.determinant() > 1e-12
                                      ? Eigen::Matrix2d(covariance.inverse())
                                      : Eigen::Matrix2d(Eigen::Matrix2d::Identity() * 1e12);
  const int c = size / 2;
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const Eigen::Vector2d d(x - c, y - c);
      kernel.at<float>(y, x) = static_cast<float>(std::exp(-0.5 * d.dot(inverse * d)));
    }
  }
  return kernel / cv::sum(kernel)[0];
}

Eigen::Vector2d OrientationLinePx(const Camera& camera, const Eigen::Quaterniond& world_from_cam_start,
                                  const Eigen::Quaterniond& world_from_cam_end, const Eigen::Vector2d& pixel) {
  const Eigen::Matrix3d k = camera.K();
  const Eigen::Matrix3d h = k * (world_from_cam_end.conjugate() * world_from_cam_start).toRotationMatrix() * k.inverse();
  const Eigen::Vector3d moved = h * pixel.homogeneous();
  Require(moved.z() > 1e-6, "orientation log: the camera turned by more than a view between the two orientations");
  return moved.hnormalized() - pixel;
}

KernelField OrientationKernelField(const Camera& camera, const Eigen::Quaterniond& world_from_cam_start,
                                   const Eigen::Quaterniond& world_from_cam_end,
                                   const OrientationPsfOptions& options) {
  options.Validate();
  camera.Validate();
  // The grid's geometry (tile centres) from a field of placeholder kernels.
  const KernelField layout(camera.width, camera.height, options.tiles_x, options.tiles_y,
                           std::vector<cv::Mat>(options.tiles_x * options.tiles_y, cv::Mat::ones(1, 1, CV_32F)));
  std::vector<cv::Mat> kernels;
  for (int ty = 0; ty < options.tiles_y; ++ty) {
    for (int tx = 0; tx < options.tiles_x; ++tx) {
      const Eigen::Vector2d line =
          OrientationLinePx(camera, world_from_cam_start, world_from_cam_end, layout.TileCentre(tx, ty));
      kernels.push_back(OrientationPsf(line, options));
    }
  }
  return KernelField(camera.width, camera.height, options.tiles_x, options.tiles_y, std::move(kernels));
}

}  // namespace unshake
