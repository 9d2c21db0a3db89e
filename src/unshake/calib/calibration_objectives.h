// The blur measures the online calibration's steps score candidates on (calib/blur_objective.h),
// built once per photo and sized by the blur the gyro implies, each evaluation counted.
#pragma once

#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "unshake/calib/blur_objective.h"
#include "unshake/calib/search_space.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"

namespace unshake {

// A BlurObjective whose every evaluation adds one to a shared count.
class CountedObjective {
 public:
  CountedObjective(const BlurObjective& objective, int* evaluations)
      : objective_(&objective), evaluations_(evaluations) {}
  double Cost(const MotionParameters& p) const {
    ++*evaluations_;
    return objective_->Cost(p);
  }
  std::vector<double> PatchCosts(const MotionParameters& p) const {
    ++*evaluations_;
    return objective_->PatchCosts(p);
  }
  double Detail(const MotionParameters& p) const {
    ++*evaluations_;
    return objective_->Detail(p);
  }
  const BlurObjective& objective() const { return *objective_; }

 private:
  const BlurObjective* objective_;
  int* evaluations_;
};

struct CalibrationObjectivesOptions {
  // Long side of the image for the coarse search and for the refinement.
  int coarse_long_side_px = 640;
  int fine_long_side_px = 1600;
  int patches = 8;
  int min_patch_px = 128;  // BlurObjectiveOptions::min_patch_px (measured there)
  BlurMeasure measure = BlurMeasure::kSpectralLikelihood;
  int spectrum_bands = 4;  // see BlurObjectiveOptions
  // Also scan the coarse grid with kDeconvSparsity: its own basins, and those of its sum with
  // `measure` (each normalized by its own spread), are refined too (they fail on different photos).
  bool hybrid_basins = true;
  // The sparsity voter's patches in the basin vote (0 = the fine ones). 24 against 8: one of 48
  // validation cases leaves a wrong basin (kodim06 at 26.6 s, -96 -> +0.04 ms), the other 47 and
  // the 7 tuning cases are unchanged (docs/calibration.md).
  int vote_patches = 24;

  void Validate() const;
};

// The largest blur (px at full resolution) over the frame and over the searched offsets.
double LargestBlurPx(const ImuLog& log, const Camera& camera, const Exposure& exposure,
                     const SearchSpace& space);

class CalibrationObjectives {
 public:
  // Builds the coarse and fine measures (and the coarse scan's second opinion) at once.
  CalibrationObjectives(const cv::Mat& blurred, const ImuLog& log, const Camera& camera,
                        const Exposure& exposure, double blur_px,
                        const CalibrationObjectivesOptions& options);
  CalibrationObjectives(const CalibrationObjectives&) = delete;
  CalibrationObjectives& operator=(const CalibrationObjectives&) = delete;

  const CountedObjective& coarse() const { return *coarse_; }
  // The coarse scan's phase-aware second opinion (kDeconvSparsity); nullptr without one.
  const CountedObjective* second() const { return second_.get(); }
  const CountedObjective& fine() const { return *fine_; }
  // The vote's phase-aware measures at the fine scale: the sparsity of the deconvolved patches
  // and Hu et al.'s autocorrelation cue on twice as many, twice as large patches. Built by
  // BuildVoters(), after the coarse scan.
  void BuildVoters();
  const CountedObjective& check() const { return *check_; }
  const CountedObjective& autocorrelation() const { return *autocorrelation_; }
  // The sparsity on this many patches of the fine size (0 = check()'s), each count built once.
  const CountedObjective& SparsityOn(int patches);

  int evaluations() const { return evaluations_; }

 private:
  const CountedObjective& Own(std::unique_ptr<BlurObjective> objective,
                              std::unique_ptr<CountedObjective>* slot);

  const cv::Mat* blurred_;
  const ImuLog* log_;
  Camera camera_;
  Exposure exposure_;
  CalibrationObjectivesOptions options_;
  BlurObjectiveOptions fine_options_;  // what the fine measure was built with
  int evaluations_ = 0;
  std::vector<std::unique_ptr<BlurObjective>> owned_;
  std::unique_ptr<CountedObjective> coarse_, second_, fine_, check_, autocorrelation_;
  std::map<int, std::unique_ptr<CountedObjective>> sparsity_by_patches_;
};

}  // namespace unshake
