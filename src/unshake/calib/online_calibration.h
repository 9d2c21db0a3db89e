// Online calibration from the blurred photo itself (Hu et al., CVPR 2016): the IMU-to-camera
// time offset, the gyro bias and optionally the readout time are chosen so that the kernels
// they imply explain the photo's blur best (BlurObjective). A coarse grid over the offset at a
// low resolution (calib/coarse_scan.h), a joint Nelder–Mead refinement of all parameters from
// several basins at a finer one (calib/basin_refinement.h; where the log is long, also from the
// bias its long-run mean suggests: calib/log_bias_search.h), then a vote of three measures among
// the basins (calib/basin_vote.h), a walk along the offset-bias valley (calib/valley_walk.h), a
// bias polish (calib/bias_polish.h), the gates (calib/calibration_gates.h) and a fit of the
// offset to the pixels of deconvolved patches (calib/reblur_fit.h).
// docs/calibration.md describes the method and its measured accuracy.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "unshake/calib/basin_refinement.h"
#include "unshake/calib/basin_vote.h"
#include "unshake/calib/bias_polish.h"
#include "unshake/calib/blur_objective.h"
#include "unshake/calib/calibration_decision.h"
#include "unshake/calib/calibration_gates.h"
#include "unshake/calib/calibration_objectives.h"
#include "unshake/calib/calibration_uncertainty.h"
#include "unshake/calib/coarse_scan.h"
#include "unshake/calib/log_bias_search.h"
#include "unshake/calib/reblur_fit.h"
#include "unshake/calib/search_space.h"
#include "unshake/calib/valley_walk.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"

namespace unshake {

// Each step's options are its own (each file says what was measured for them).
struct OnlineCalibrationOptions {
  CalibrationTargets targets;
  SearchSpaceOptions search;                // what may vary, within which bounds
  CalibrationObjectivesOptions objectives;  // working sizes, patches, measures
  CoarseScanOptions coarse;                 // calib/coarse_scan.h
  LogBiasSearchOptions log_bias;            // calib/log_bias_search.h
  BasinRefinementOptions refinement;        // calib/basin_refinement.h
  BasinVoteOptions vote;                    // calib/basin_vote.h
  CalibrationValleyOptions valley;          // calib/valley_walk.h
  BiasPolishOptions polish;                 // calib/bias_polish.h
  // Last, the offset fitted to the pixels of deconvolved patches (calib/reblur_fit.h), kept where
  // its data term drops. Measured with the pipeline's restoration over the seven simulated
  // cases: calibrated - true log -1.25 -> -0.76 dB on average (docs/calibration.md, "Reblur fit").
  bool reblur_fit = true;
  ReblurFitOptions reblur;
  CalibrationGateOptions gates;  // calib/calibration_gates.h
  // The estimate's uncertainty per parameter, and the rule that keeps the given value of a
  // parameter the photo does not determine (calib/calibration_uncertainty.h).
  CalibrationUncertaintyOptions uncertainty;

  // Every option, before any search runs.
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
  using Candidate = CalibrationCandidate;  // calib/basin_vote.h
  std::vector<Candidate> candidates;
  // Per measure (spectral, sparsity, autocorrelation): the share of patches whose best candidate
  // is the chosen one, and the share on which it beats the given values.
  std::vector<double> patch_agreement, patch_beats_given;
  Eigen::Vector3d log_bias = Eigen::Vector3d::Zero();  // the log's long-run mean (calib/log_bias.h)
  bool log_bias_searched = false, log_bias_chosen = false;
  double valley_shift_ms = 0;  // where the valley walk moved the offset (0: not run or stayed)
  std::vector<ValleyWalkResult::Point> valley_profile;
  double reblur_cost_change = 0;  // the reblur fit's data term, end over start − 1
  // The share of the vote's measures that chose the basin (1/3, 2/3, 1; 0 where none voted).
  double vote_share = 0;
  // The estimate's uncertainty (measured once the search has an estimate) and what the apply
  // rule decided for each parameter (calib/calibration_uncertainty.h).
  CalibrationUncertainty uncertainty;
  ParameterDecisions parameters;
  double seconds = 0;
  CalibrationDecision outcome = CalibrationDecision::kNothingToCalibrate;
  std::string decision;  // DecisionMessage(outcome): the report's "decision"

  std::string BriefReport() const;
};

struct OnlineCalibrationResult {
  Camera camera;      // the given camera with time_offset_ns (and readout_ns) calibrated
  Exposure exposure;  // with readout_ns calibrated when asked
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  // 0..1: P(|offset error| <= 2 ms) from the offset's uncertainty (CalibrationUncertainty); the
  // streaks' confidence where they gave the offset; 0 for a low-detail photo.
  double confidence = 0;
  bool applied = false;  // IsApplied(summary.outcome); false: the given values were kept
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
