// Kernels from two orientations only (an orientation log: Android's rotation vector read at the
// exposure's start and end, no gyro rates in between): the seed's model. Each pixel moves along
// the line from p to H·p, H = K·R(t₂)ᵀ·R(t₁)·K⁻¹ (R world_from_cam, DESIGN.md), and its kernel
// is a 2-D Gaussian centred on the line's middle (the latent is the mid-exposure view) with
// variance γ·D along the line and γ·D/3 across it (D the line's length in px), convolved with
// an isotropic Gaussian k_c for the shake of the shutter press, which no orientation pair sees.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "unshake/kernel/kernel_field.h"
#include "unshake/sensor/camera.h"

namespace unshake {

struct OrientationPsfOptions {
  // Variance per px of line length (px). γ = D/12 matches a uniform line's variance D²/12;
  // 1 matches it at D = 12 px, the middle of the seed's smallest category.
  double gamma_px = 1.0;
  double press_sigma_px = 0.5;  // k_c's σ
  int tiles_x = 8, tiles_y = 6;

  void Validate() const;
};

// The kernel of a pixel displaced by `line_px` (from its position at the exposure's start to
// its end): CV_32FC1, odd square size, sum 1, centred.
cv::Mat OrientationPsf(const Eigen::Vector2d& line_px, const OrientationPsfOptions& options);

// The line each tile centre moves along between the two orientations, and the field of kernels.
Eigen::Vector2d OrientationLinePx(const Camera& camera, const Eigen::Quaterniond& world_from_cam_start,
                                  const Eigen::Quaterniond& world_from_cam_end, const Eigen::Vector2d& pixel);
KernelField OrientationKernelField(const Camera& camera, const Eigen::Quaterniond& world_from_cam_start,
                                   const Eigen::Quaterniond& world_from_cam_end,
                                   const OrientationPsfOptions& options = {});

}  // namespace unshake
