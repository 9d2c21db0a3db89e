// The rotation centre from the blurred photo: a hand turns the camera about a wrist or elbow r
// behind the lens, and the lens's swing τ(t) = (I - R_r(t)) r adds f·τ/Z of blur
// (docs/translation.md). From one photo only r/Z is observable (the warp depends on τ/Z alone), so
// that ratio is estimated: the kernels of the gyro's motion plus that swing are scored against
// edge-rich patches by a blur measure (blur_objective.h's PatchBlurCost). The z component
// (a pivot behind the lens makes pitch and yaw blur 1 + |r_z|/Z times longer) is well observed;
// the lateral ones only through the roll, and far less well. docs/calibration_streaks.md gives the
// accuracy.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "unshake/calib/blur_objective.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/sensor/camera.h"

namespace unshake {

struct RotationCentreOptions {
  int max_long_side_px = 1024;  // working scale
  int patches = 12;
  int patch_px = 0;  // at the working scale; 0 = from the blur (64..256)
  // The phase-aware sparsity of the deconvolved patches: on the simulated cases it found r/Z within
  // 0.025 where the spectral likelihood was off by up to 0.1 (its per-band spectrum fit absorbs
  // part of a kernel's length change).
  BlurMeasure measure = BlurMeasure::kDeconvSparsity;
  int spectrum_bands = 4;
  // The search box for r/Z. A hand-held camera turns about a point behind it (r_z < 0) or a few
  // cm in front at most; a pivot far in front would cancel the rotation's blur, and where the
  // photo's own spectrum can absorb the lost blur the measure would take that for sharpness.
  double min_z = -1.5, max_z = 0.2;
  double max_lateral = 0.5;  // |x|, |y| components
  bool lateral = true;       // also the x and y components (else only z)
  double grid_step = 0.05;   // the z component's coarse grid
  int max_evaluations = 200;

  void Validate() const;
};

struct RotationCentreEstimate {
  Eigen::Vector3d pivot_over_depth = Eigen::Vector3d::Zero();  // r / Z (camera axes)
  double cost = 0;                // the measure at the estimate (mean over patches)
  double cost_rotation_only = 0;  // ... at r = 0
  // How far the estimate moves the kernels from rotation only: the largest change of a
  // trajectory point over the patches, full-resolution px (≲ 1: not worth applying).
  double kernel_change_px = 0;
  int evaluations = 0;
  int patches = 0;

  // The pivot for a scene at `depth_m`.
  Eigen::Vector3d PivotAt(double depth_m) const { return pivot_over_depth * depth_m; }
};

// `motion` is the gyro's (offset and bias already calibrated; any translation it has is replaced),
// `blurred` the linear photo of `camera`'s size.
RotationCentreEstimate EstimateRotationCentre(const cv::Mat& blurred, const CameraMotion& motion,
                                              const Camera& camera, const Exposure& exposure,
                                              const RotationCentreOptions& options = {});

// `motion` turning about the point r = pivot_over_depth (metres) with the scene at 1 m: the same
// warps as any r and Z of that ratio.
CameraMotion WithPivotOverDepth(const CameraMotion& motion,
                                const Eigen::Vector3d& pivot_over_depth);

}  // namespace unshake
