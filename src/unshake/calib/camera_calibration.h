// Intrinsics and IMU axes from a series of ordinary photos and the gyro log recorded while they
// were taken (the "consumer photo" calibration): between two photos the camera mostly rotates,
// so matched features obey x_j ~ K R_ij K^-1 x_i with R_ij from the integrated gyro. For each
// of the 24 signed axis permutations imu_to_camera = A, R_ij = A M_ij A^T (M_ij the gyro's
// rotation in IMU axes); fx (and optionally fy, cx, cy) is fitted by a scan over the field of
// view and a robust Ceres refinement, and the permutation with the smallest median
// reprojection error wins. docs/intrinsics.md describes the method and its accuracy.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "unshake/calib/feature_matching.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"
#include "unshake/util/progress.h"

namespace unshake {

struct CameraCalibrationOptions {
  // fy = fx unless asked; cx, cy stay where the initial camera has them unless asked.
  bool fit_fy = false;
  bool fit_principal_point = false;
  // The initial scan over the horizontal field of view (degrees), log-spaced in fx.
  double min_fov_deg = 15, max_fov_deg = 150;
  int fov_steps = 64;
  // Cauchy loss scale, as a fraction of the long side (at least 1 px).
  double loss_scale = 0.002;
  int max_iterations = 50;
  // Also search the time offset within ± range of the camera's (grid step, then a golden
  // section refinement); off, the given offset is used.
  bool fit_time_offset = false;
  int64_t time_offset_range_ns = 100'000'000;
  int64_t time_offset_step_ns = 4'000'000;
  // Refusals: a pair counts with at least this many matches; at least `min_pairs` must count.
  int min_matches = 20;
  int min_pairs = 2;
  // The gyro rotations between the counted pairs must spread over two axes at least this much
  // (RMS degrees about the second principal axis): rotation about one axis leaves the
  // permutation ambiguous, and no rotation leaves fx unknown.
  double min_rotation_deg = 0.5;
  FeatureMatchOptions features;

  void Validate() const;
};

// Matched pixels between photos i and j (x_j ~ K R_ij K^-1 x_i).
struct PhotoPair {
  int i = 0, j = 0;
  std::vector<Eigen::Vector2d> x_i, x_j;
};

// One axis permutation's best fit.
struct AxisCandidate {
  Eigen::Matrix3d cam_from_imu = Eigen::Matrix3d::Identity();
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double median_error_px = 0;      // symmetric transfer error over all matches
  double rms_inlier_error_px = 0;  // over matches within 3x the loss scale
  double inlier_fraction = 0;
  int iterations = 0;
};

struct CameraCalibrationSummary {
  int photos = 0;
  int pairs = 0, pairs_used = 0;
  int matches = 0;                            // in the pairs used
  double rotation_spread_deg[3] = {0, 0, 0};  // RMS about the principal axes, largest first
  double max_pair_rotation_deg = 0;
  std::vector<AxisCandidate> candidates;  // all 24, best first
  // Second-best median error over the best: how clearly the permutation stands out.
  double margin = 0;
  // With fit_time_offset: (offset s, the best median error px over all permutations) per
  // grid offset.
  std::vector<std::pair<double, double>> time_offset_curve;
  double time_offset_s = 0;  // the one used
  double seconds = 0;

  std::string BriefReport() const;
};

struct CameraCalibrationResult {
  // The initial camera with fx, fy, (cx, cy), cam_from_imu (and time_offset_ns) calibrated.
  Camera camera;
  CameraCalibrationSummary summary;
};

// Calibrates from matched pairs. `times_ns` holds each photo's time on the camera clock (the
// middle of its exposure); `initial` gives the photos' size, the time offset and cx, cy.
// Throws std::invalid_argument when the log does not cover a photo's time, or the photos have
// too few matches or too little rotation (see the options).
CameraCalibrationResult CalibrateCamera(const std::vector<PhotoPair>& pairs,
                                        const std::vector<int64_t>& times_ns, const ImuLog& log,
                                        const Camera& initial,
                                        const CameraCalibrationOptions& options = {});

// The whole job: features of each photo (loaded one at a time by `photo(k)`, linear, all of
// `initial`'s size), matches between consecutive photos, then CalibrateCamera.
CameraCalibrationResult CalibrateCameraFromPhotos(const std::function<cv::Mat(int)>& photo,
                                                  const std::vector<int64_t>& times_ns,
                                                  const ImuLog& log, const Camera& initial,
                                                  const CameraCalibrationOptions& options = {},
                                                  const ProgressCallback& progress = nullptr);

}  // namespace unshake
