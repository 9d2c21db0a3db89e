// The photo job end to end: gyro log -> camera motion -> kernel field -> restored photo,
// with a report of what was done and how long each stage took.
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "unshake/calib/kernel_refinement.h"
#include "unshake/calib/online_calibration.h"
#include "unshake/guard/guard.h"
#include "unshake/kernel/kernel_field.h"
#include "unshake/motion/orientation_filter.h"
#include "unshake/motion/translation_source.h"
#include "unshake/pipeline/face_adaptive.h"
#include "unshake/restore/deconvolve.h"
#include "unshake/restore/low_light.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"

namespace unshake {

struct PhotoOptions {
  Camera camera;      // of the photo's size (see CameraForImage)
  Exposure exposure;  // on the camera clock
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  // Take the gyro bias from sensor fusion instead (motion/orientation_filter.h): the bias the
  // complementary filter has learned from the accelerometer (and magnetometer) by the exposure.
  bool fuse_gyro_bias = false;
  OrientationFilterOptions fusion;
  // Camera translation and scene depth (docs/translation.md); off (a far scene) by default.
  TranslationOptions translation;
  KernelFieldOptions kernels;
  // The smallest tile restoration runs on (0: RestorationTilePx of the field).
  int restore_tile_px = 0;
  // Where the tiles alone restore (no exact model): restoration tiles up to this many blur
  // lengths (guard.h's PredictedBlurPx), as long as neighbouring tiles' trajectories differ by
  // at most restore_difference_fraction of the blur's length (0: the measured defaults).
  double restore_tile_blurs = 0;
  double restore_difference_fraction = 0;
  DeconvOptions deconv;
  ProgressCallback progress;
  // Online calibration (time offset, gyro bias, ...) from the photo itself before deblurring;
  // the report then has "calibration" (calib/online_calibration.h).
  bool calibrate = false;
  OnlineCalibrationOptions calibration;
  // Refine the restoration kernels from the photo (calib/kernel_refinement.h); the report then
  // has "refinement".
  bool refine = false;
  KernelRefinementOptions refinement;
  // Never worse than the input (guard/guard.h): skip a blur too small to restore, keep the input
  // where the log does not explain the photo's blur.
  GuardOptions guard;
  // Faces given the full or a gentle restoration, as the face classifier decides
  // (face_adaptive.h); the report then has "faces".
  FaceAdaptiveOptions faces;
  // Noisy photos: the restoration's residual noise removed (restore/low_light.h); the report
  // then has "low_light".
  LowLightOptions low_light;
};

struct PhotoResult {
  cv::Mat latent;        // linear, the input's size and channels
  bool restored = true;  // false: the guard kept the input (`latent` is the input)
  KernelField field;
  DeconvSummary deconv;
  std::vector<std::string> warnings;
  nlohmann::json report;  // DESIGN.md's --report content
};

// The camera motion of the exposure: the gyro's rotation, plus translation when `options` ask
// for it (`translation` then says what was used).
CameraMotion PhotoMotion(const ImuLog& log, const PhotoOptions& options,
                         TranslationSummary* translation = nullptr);

// The report's "translation" entry.
nlohmann::json DescribeTranslation(const TranslationSummary& translation);

// The kernel field of the exposure described by `options` (validates coverage of the log).
KernelField PhotoKernelField(const ImuLog& log, const PhotoOptions& options);

// The field DeblurPhoto restores with (before --refine): `field` (the exposure's kernel field
// from `motion`) rebuilt on tiles of at least options.restore_tile_px, or RestorationTilePx,
// and where the tiles alone restore, coarser still while the motion varies slowly.
KernelField PhotoRestorationField(const CameraMotion& motion, const KernelField& field,
                                  const PhotoOptions& options);

// Deblurs a linear photo. Throws std::invalid_argument for inconsistent inputs (sizes, a log
// that does not cover the exposure).
PhotoResult DeblurPhoto(const cv::Mat& blurred, const ImuLog& log, const PhotoOptions& options);

// `camera` for an image of width x height: itself if the sizes match, scaled if the image is a
// uniformly resized version (aspect within 1%); otherwise std::invalid_argument.
Camera CameraForImage(const Camera& camera, int width, int height, std::string* warning = nullptr);

// The smallest tile the photo pipeline restores on for this field: half the kernel size, at
// least 48 px, and large enough for at most ~400 tiles (finer kernel grids are coarsened for
// restoration; measured in docs/photo.md).
int RestorationTilePx(const KernelField& field);

// Summary of a kernel field for reports: grid, kernel extents, and a blur category.
nlohmann::json DescribeKernelField(const KernelField& field);

}  // namespace unshake
