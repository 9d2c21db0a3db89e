// Refines the gyro's kernel field from the photo itself (Hu et al., CVPR 2016, eq. 10–11): every
// tile's kernel is a weighted sum of the kernels of camera poses sampled around the sensor's
// trajectory, and the pose weights (shared by all tiles) are fitted to edge-rich regions,
// alternating with their latent images, coarse to fine, pulled toward the sensor's weights.
// A tile keeps its sensor kernel unless the refined one scores better on the blur measure of
// calib/blur_objective.h. docs/calibration.md, "Kernel refinement", describes and measures it.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "unshake/calib/blur_objective.h"
#include "unshake/kernel/kernel_field.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/sensor/camera.h"

namespace unshake {

struct KernelRefinementOptions {
  int levels = 3;        // coarse-to-fine pyramid, √2 between levels
  int alternations = 3;  // latent image / pose weights per level
  int cg_iterations = 10;
  // The sampled poses: at pose times `time_bins` per exposure, displaced on a (2r+1)² grid of
  // spacing reach_px / r around the sensor's pose (px at full resolution).
  int time_bins = 12;
  double reach_px = 2.0;
  int reach_steps = 2;  // r
  // Pull toward the sensor's weights, relative to the data term's typical curvature.
  double prior = 0.3;
  int regions = 8;  // edge-rich regions the weights are fitted on
  // Latent step: Wiener with this gradient weight, then only this fraction of the strongest
  // gradients kept for the weight step.
  double latent_lambda = 0.01;
  double keep_fraction = 0.1;
  // The working scale keeps the largest kernel within this many pixels.
  int max_kernel_px = 64;
  // The measure that decides, per tile, between the sensor's and the refined kernel.
  BlurMeasure measure = BlurMeasure::kDeconvSparsity;
  // ... by at least this fraction of the sensor kernel's cost.
  double min_gain = 0.0;

  void Validate() const;
};

struct KernelRefinementSummary {
  int tiles = 0;
  int refined = 0;  // tiles whose refined kernel scored better (and was used)
  int regions = 0;
  double scale = 1;             // working scale
  double weight_change = 0;     // ‖w − w_sensor‖₁ / ‖w_sensor‖₁
  double mean_cost_change = 0;  // over the refined tiles (negative = better)
  double seconds = 0;
};

struct KernelRefinementResult {
  KernelField field;  // the sensor's grid, kernels refined where they scored better
  KernelRefinementSummary summary;
};

// `blurred`: the linear photo (CV_32FC1/3) of `camera`'s size; `sensor`: the field built from
// `motion` (BuildKernelField) for that camera and exposure.
KernelRefinementResult RefineKernelField(const cv::Mat& blurred, const CameraMotion& motion,
                                         const Camera& camera, const Exposure& exposure,
                                         const KernelField& sensor,
                                         const KernelRefinementOptions& options = {});

}  // namespace unshake
