// How well a candidate set of motion parameters explains a blurred photo, from the photo alone.
//
// A few edge-rich patches are taken from a (downscaled) grey version of the photo. For a
// candidate time offset, gyro bias, readout time and IMU-to-camera rotation, the kernel at each
// patch centre is rasterized from the gyro and scored against the patch by one of the measures
// below (lower cost = the candidate explains the blur better). docs/calibration.md compares them.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "unshake/motion/camera_motion.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"

namespace unshake {

enum class BlurMeasure {
  // Gaussian marginal likelihood of the patch's gradient power spectrum given the kernel:
  // gradients of sharp images are close to white, so E|∇B(ω)|² = s²|K(ω)|² + σ²|D(ω)|² per
  // patch (s² fitted). Phase-blind, no deconvolution; the log-determinant term keeps it from
  // preferring the least blur (unlike MAP scores).
  kSpectralLikelihood,
  // Wiener-deconvolve the patch with the kernel, then the normalized sparsity ‖∇x‖₁/‖∇x‖₂ of the
  // result (Krishnan et al. 2011): residual blur and ringing both make gradients denser.
  kDeconvSparsity,
  // Wiener-deconvolve, then Hu et al.'s residual-blur cue: the energy of the autocorrelation of
  // the result's derivatives away from its central peak, relative to the peak.
  kAutocorrelationPeak,
};

std::string BlurMeasureName(BlurMeasure measure);
BlurMeasure ParseBlurMeasure(const std::string& name);

// The parameters a candidate varies.
struct MotionParameters {
  int64_t time_offset_ns = 0;  // camera_time = imu_time + offset
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  int64_t readout_ns = 0;
  Eigen::Matrix3d cam_from_imu = Eigen::Matrix3d::Identity();
};

// The gyro's motion over `exposure` under `parameters` (offset, bias, readout, axes), with
// `exposure`'s readout set to theirs; nullopt where the log does not cover it or has a gap
// inside it (a candidate the searches then score +infinity).
std::optional<CameraMotion> MotionForParameters(const ImuLog& log, Exposure& exposure,
                                                const MotionParameters& parameters);

// The photo as the image-based measures see it: grey, shrunk (area averaging) so its long
// side is at most `max_long_side_px`, with `camera` scaled to it (`scale`: working / full px).
struct WorkingPhoto {
  cv::Mat grey;  // CV_32FC1; its own copy
  Camera camera;
  double scale = 1;
};
WorkingPhoto MakeWorkingPhoto(const cv::Mat& blurred, const Camera& camera, int max_long_side_px);

struct BlurObjectiveOptions {
  BlurMeasure measure = BlurMeasure::kSpectralLikelihood;
  // The photo is downscaled so that its long side is at most this (1 = never upscaled).
  int max_long_side_px = 1024;
  int patches = 8;
  // Patch side at the working scale; 0 = chosen from the blur (2.5x its extent, within
  // min_patch_px..256).
  int patch_px = 0;
  // Measured on 12 validation cases (docs/calibration.md, "Validation set"): 64 / 96 / 128 / 192
  // gave calibrated - true log -1.73 / -1.35 / -0.82 / -3.00 dB on average, and offsets beyond
  // 5 ms on 3 / 1 / 0 / 2 of them. Small patches hold too few frequencies for the likelihood.
  int min_patch_px = 128;
  // Blur extent (px at full resolution) used to size patches when patch_px = 0.
  double expected_blur_px = 32;
  // kSpectralLikelihood: the sharp gradient spectrum is flat within this many radial bands (its
  // level fitted per band), so that the image's own spectral fall-off is not taken for blur.
  int spectrum_bands = 1;
  // Patches with more than this fraction of saturated pixels are not used.
  double max_saturated_fraction = 0.01;

  void Validate() const;
};

class BlurObjective {
 public:
  // `blurred` is the linear photo (CV_32FC1/3) of `camera`'s size. Throws std::invalid_argument
  // for inconsistent sizes.
  BlurObjective(const cv::Mat& blurred, const ImuLog& log, const Camera& camera,
                const Exposure& exposure, const BlurObjectiveOptions& options = {});
  ~BlurObjective();
  BlurObjective(const BlurObjective&) = delete;
  BlurObjective& operator=(const BlurObjective&) = delete;

  // The cost (mean over patches; lower is better). +infinity where the log does not cover the
  // exposure under these parameters.
  double Cost(const MotionParameters& parameters) const;
  // Per-patch costs (same units), for diagnostics.
  std::vector<double> PatchCosts(const MotionParameters& parameters) const;
  // The photo's own detail under these parameters (kSpectralLikelihood with >= 2 bands; 1
  // otherwise): the sharp gradient spectrum the likelihood fits, its mean level in the upper half
  // of the frequencies over the lower half, median over patches. Sharp photos' gradients are
  // close to white (~0.1-1); an upscaled or smooth photo has next to nothing at the pixel scale,
  // and then the kernels' fine structure, which tells the parameters apart, cannot be seen.
  double Detail(const MotionParameters& parameters) const;

  // Offsets for which the log covers the whole exposure: [min, max].
  int64_t MinOffsetNs() const;
  int64_t MaxOffsetNs() const;

  double scale() const;  // working scale relative to the photo
  int patch_px() const;
  int patches() const;
  // Mean texture score of the chosen patches: the smallest eigenvalue of the gradients'
  // structure tensor (per pixel) over what the noise alone gives (2σ²); ~1 for a textureless
  // photo, well above for one with edges in two directions.
  double texture() const;
  double noise_sigma() const;                 // estimated at the working scale
  std::vector<cv::Rect> patch_rects() const;  // at the working scale

 private:
  std::vector<double> PatchCostsAndLevels(const MotionParameters& parameters,
                                          std::vector<std::vector<double>>* levels) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  friend double PatchBlurCost(const cv::Mat&, const cv::Mat&, BlurMeasure, double, int);
};

// One measure on one grey patch (square, even side) for a kernel at the patch's scale: for
// callers that hold their own kernels (calib/kernel_refinement.h). Lower is better.
double PatchBlurCost(const cv::Mat& patch, const cv::Mat& kernel, BlurMeasure measure,
                     double noise_sigma, int spectrum_bands = 4);

}  // namespace unshake
