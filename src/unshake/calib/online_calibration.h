// Online calibration from the blurred photo itself (Hu et al., CVPR 2016): the IMU-to-camera
// time offset, the gyro bias and optionally the readout time are chosen so that the kernels
// they imply explain the photo's blur best (BlurObjective). A coarse grid over the offset at a
// low resolution, a joint Nelder–Mead refinement of all parameters from several basins at a
// finer one (and, where the log is long, from the bias its long-run mean suggests:
// calib/log_bias.h), then a vote of three measures among the basins, a walk along the
// offset-bias valley (calib/valley_walk.h), a bias polish and a fit of the offset to the pixels
// of deconvolved patches (calib/reblur_fit.h).
// docs/calibration.md describes the method and its measured accuracy.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "unshake/calib/blur_objective.h"
#include "unshake/calib/reblur_fit.h"
#include "unshake/calib/valley_walk.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"

namespace unshake {

// What to calibrate. The command line spells it "time-offset,gyro-bias,readout,rotation-centre".
struct CalibrationTargets {
  bool time_offset = true;
  bool gyro_bias = true;
  bool readout = false;
  bool rotation_centre = false;  // r/Z, by the photo pipeline (calib/rotation_centre.h)

  // Parses a comma-separated list; "" means the default (time offset and gyro bias).
  static CalibrationTargets Parse(const std::string& list);
  std::string ToString() const;
  bool any() const { return time_offset || gyro_bias || readout; }
};

struct OnlineCalibrationOptions {
  CalibrationTargets targets;
  // The offset is searched over given ± range (clipped to where the log covers the exposure).
  int64_t offset_range_ns = 150'000'000;
  // Coarse grid step; 0 = from the exposure (duration / 8, within 1..4 ms).
  int64_t coarse_step_ns = 0;
  // Long side of the image for the coarse search and for the refinement.
  int coarse_long_side_px = 640;
  int fine_long_side_px = 1600;
  int patches = 8;
  int min_patch_px = 128;  // BlurObjectiveOptions::min_patch_px (measured there)
  int refine_starts = 3;   // the best coarse minima refined
  int max_refine_evaluations = 100;
  double max_bias_rad_s = 0.2;  // per component, around the given bias
  // A Gaussian prior on the bias change, in the units it is observable in: cost +=
  // bias_prior * drift², drift = the kernel drift (px) the change causes over the exposure at the
  // frame corner. Keeps an unobservable bias at its given value.
  double bias_prior = 0.002;
  // The log's own bias (calib/log_bias.h): where the log spans at least `log_bias_min_span_s`
  // and its long-run mean moves the kernels by at least `log_bias_min_drift_px` from the given
  // bias, the coarse scan is repeated at that bias and its best basins are refined from it; the
  // vote chooses among all candidates (docs/calibration.md, "The log's own bias").
  bool log_bias_search = true;
  double log_bias_min_span_s = 20;
  double log_bias_min_drift_px = 0.5;
  // Those searches keep the bias at the log's (the offset alone refined), and where one of them
  // wins the vote the valley walk and the bias polish are skipped. false: the bias is refined
  // from the log's, with the bias prior centred there.
  bool log_bias_fixed = true;
  // There, the offset is then scanned over ± log_bias_scan_ms in these steps on the walk's judge.
  double log_bias_scan_ms = 2.0;
  double log_bias_scan_step_ms = 0.25;
  // Refined candidates whose offsets end within this of each other are one basin in the vote.
  double basin_merge_ms = 2.0;
  // The refinement moves the bias with the offset by the log's mean angular acceleration over
  // the exposure, so that an offset step leaves the kernels' linear drift alone (an offset
  // change and a bias change are otherwise nearly the same kernel change; docs/calibration.md).
  // Off: it moved coffee's offset by +6 ms and kodim07's by -2.5 ms (docs/calibration.md).
  bool decorrelate_bias = false;
  double max_readout_change = 0.5;  // readout searched within ± this fraction (or ±20 ms if 0)
  BlurMeasure measure = BlurMeasure::kSpectralLikelihood;
  int spectrum_bands = 4;  // see BlurObjectiveOptions
  // Also scan the coarse grid with kDeconvSparsity: its own basins, and those of its sum with
  // `measure` (each normalized by its own spread), are refined too (they fail on different photos).
  bool hybrid_basins = true;
  // After the basin is chosen, Nelder–Mead over the bias alone on the sparsity of the deconvolved
  // patches (phase-aware) from the spectral optimum, with its own bias prior; kept where the
  // autocorrelation cue agrees. 0 = off.
  int polish_evaluations = 30;
  double polish_bias_prior = 0.0;
  // The polish's own sparsity patches (0 = the fine patches), its offset reach (ms; 0 = the
  // offset stays fixed) and whether it is kept only where the autocorrelation cue agrees.
  // 24 patches against the 8 fine ones, pipeline restoration: calibrated - true log -2.60 ->
  // -2.47 dB over 48 validation cases, -1.65 -> -1.53 over the 7 tuning ones (docs/calibration.md).
  int polish_patches = 24;
  double polish_offset_ms = 0.0;
  bool polish_gate = true;
  double polish_step_rad_s = 0.003;  // the polish's first simplex step per bias component
  // The sparsity voter's patches in the basin vote (0 = the fine ones). 24 against 8: one of 48
  // validation cases leaves a wrong basin (kodim06 at 26.6 s, -96 -> +0.04 ms), the other 47 and
  // the 7 tuning cases are unchanged (docs/calibration.md).
  int vote_patches = 24;
  // After the basin vote: a walk along the offset-bias valley around the chosen point, the bias
  // re-fitted on the refinement's cost at each offset, the point chosen by the sparsity of
  // `valley_judge_patches` deconvolved patches (calib/valley_walk.h; docs/calibration.md,
  // "Valley walk"). Needs both the offset and the bias calibrated.
  bool valley_walk = true;
  ValleyWalkOptions valley;
  bool valley_gate =
      true;  // the walk's move is kept only where the autocorrelation cue is not worse
  int valley_judge_patches = 24;
  // Last, the offset (and, if `reblur.fit_bias`, the bias) fitted to the pixels of deconvolved
  // patches (calib/reblur_fit.h), kept where its data term drops. Measured with the pipeline's
  // restoration over the seven simulated cases: calibrated - true log -1.25 -> -0.76 dB on
  // average (docs/calibration.md, "Reblur fit").
  bool reblur_fit = true;
  ReblurFitOptions reblur;
  // An optional fourth opinion in the basin vote (e.g. a light-streak cue): lower is better,
  // +infinity = no opinion. It votes for its best candidate like the three built-in measures, and
  // the confidence becomes the share of four.
  std::function<double(const MotionParameters&)> extra_measure;
  // Light streaks (calib/light_streaks.h): with at least this streak confidence (daylight
  // photos: <= 0.18, simulated night photos ~0.8) and no extra_measure, the offset comes from
  // the streaks' shapes alone (the bias stays as given). > 1: off.
  double min_streak_confidence = 0.4;
  // Below this confidence the given values are kept.
  double min_confidence = 0.1;
  // Patches whose mean texture-to-noise ratio (BlurObjective::texture) is below this make the
  // photo "textureless".
  double min_texture = 1.5;
  // Below this BlurObjective::Detail (at the chosen candidate) the photo is "low-detail": nothing
  // at the pixel scale shows the kernels' fine structure, so the measures' choice is not trusted
  // (confidence 0, the given values kept). Measured: 0.17-0.82 on the simulated cases made from
  // real photos, 0.016 on the benchmark's 8x upscale, 0.005 on a photo shrunk 8x and blown up
  // again (docs/calibration.md).
  double min_detail = 0.05;

  void Validate() const;
};

struct OnlineCalibrationSummary {
  int evaluations = 0;
  int patches = 0;
  double coarse_scale = 1, fine_scale = 1;
  int coarse_patch_px = 0, fine_patch_px = 0;
  double texture = 0;
  double detail = 0;      // BlurObjective::Detail at the chosen candidate (fine scale)
  int light_streaks = 0;  // streaks found (used when their confidence is high enough)
  double streak_confidence = 0;
  double blur_px = 0;     // the largest blur over the searched offsets (full resolution)
  double cost_given = 0;  // at the fine scale
  double cost_best = 0;
  // How much better the chosen basin is than the runner-up basin (sparsity units) and than the
  // given values (spectral units).
  double margin_runner_up = 0;
  double margin_given = 0;
  std::vector<std::pair<double, double>> coarse_curve;  // (offset s, cost)
  // Every refined basin, then the given values: where it ended and how each measure saw it
  // (the basin vote; docs/calibration.md).
  struct Candidate {
    double offset_s = 0;
    Eigen::Vector3d bias = Eigen::Vector3d::Zero();
    bool from_log_bias = false;  // refined around the log's own bias
    double fine_cost = 0;        // the refinement's measure at the fine scale
    double coarse_score = 0;     // the coarse combined score
    std::vector<double> checks;  // sparsity, autocorrelation (fine scale)[, extra_measure]
    std::vector<std::vector<double>> patch_costs;  // spectral, sparsity, autocorrelation
  };
  std::vector<Candidate> candidates;
  // Per measure (spectral, sparsity, autocorrelation): the share of patches whose best candidate
  // is the chosen one, and the share on which it beats the given values.
  std::vector<double> patch_agreement, patch_beats_given;
  Eigen::Vector3d log_bias = Eigen::Vector3d::Zero();  // the log's long-run mean (calib/log_bias.h)
  bool log_bias_searched = false, log_bias_chosen = false;
  double valley_shift_ms = 0;  // where the valley walk moved the offset (0: not run or stayed)
  std::vector<ValleyWalkResult::Point> valley_profile;
  double reblur_cost_change = 0;  // the reblur fit's data term, end over start − 1
  double seconds = 0;
  std::string decision;  // "applied", or why the given values were kept

  std::string BriefReport() const;
};

struct OnlineCalibrationResult {
  Camera camera;      // the given camera with time_offset_ns (and readout_ns) calibrated
  Exposure exposure;  // with readout_ns calibrated when asked
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  double confidence = 0;  // 0..1
  bool applied = false;   // false: the given values were kept
  // The estimate even when it was not applied.
  int64_t estimated_time_offset_ns = 0;
  Eigen::Vector3d estimated_gyro_bias_rad_s = Eigen::Vector3d::Zero();
  int64_t estimated_readout_ns = 0;
  OnlineCalibrationSummary summary;
};

// Calibrates from a linear photo (of `camera`'s size) and the gyro log of its exposure.
// `gyro_bias_rad_s` is the bias given (the search starts there).
OnlineCalibrationResult CalibrateOnline(const cv::Mat& blurred, const ImuLog& log,
                                        const Camera& camera, const Exposure& exposure,
                                        const Eigen::Vector3d& gyro_bias_rad_s,
                                        const OnlineCalibrationOptions& options = {});

// The 24 proper rotations that permute and sign-flip the axes (signed permutation matrices with
// determinant +1).
std::vector<Eigen::Matrix3d> SignedAxisPermutations();

}  // namespace unshake
