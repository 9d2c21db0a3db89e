// The offset-bias valley. Over one exposure a later offset reads ω(t − δ) ≈ ω(t) − αδ, which a
// bias change of −αδ undoes (α the mean angular acceleration), so the offset and the bias trade
// along a valley in which only second-order kernel changes tell the points apart: a bend of the
// kernels, quadratic in time. A bend and its mirror image have the same power spectrum, so the
// phase-blind spectral likelihood that the refinement minimizes can hold a second minimum along
// the valley, 5-8 ms from the truth on the photos measured (docs/calibration.md, "Valley walk").
// This walks the valley, the bias re-fitted at each offset on the refinement's own cost, and
// lets a phase-aware measure choose the point.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "unshake/calib/blur_objective.h"
#include "unshake/calib/calibration_objectives.h"
#include "unshake/calib/search_space.h"
#include "unshake/sensor/imu_log.h"

namespace unshake {

struct ValleyWalkOptions {
  int64_t reach_ns = 10'000'000;  // offsets from ± reach around the start
  int64_t step_ns = 1'000'000;
  int bias_evaluations = 30;       // Nelder–Mead over the bias at each offset
  double bias_step_rad_s = 0.003;  // its first simplex step per component
  int basin_steps = 2;             // a basin's point is the fit's lowest within ± this many steps
  // A basin replaces the start only where the judge's cost is lower by this fraction of it.
  double min_judge_gain = 0.003;
  // The bias change per ms of offset that keeps the kernels' linear drift (−α, rad/s per ms):
  // each point starts from its neighbour's bias moved by this.
  Eigen::Vector3d bias_per_ms = Eigen::Vector3d::Zero();

  void Validate() const;
};

struct ValleyWalkResult {
  // The start and the fit's basins along the valley are judged; the lowest wins.
  MotionParameters parameters;
  double judge_start = 0, judge_best = 0;
  int evaluations = 0;
  struct Point {
    int64_t time_offset_ns = 0;
    Eigen::Vector3d bias = Eigen::Vector3d::Zero();
    double fit_cost = 0, judge_cost = 0;  // judge_cost: NaN where not judged
  };
  std::vector<Point> profile;
};

// `fit_cost` is minimized over the bias at each offset; `judge_cost` chooses among the points.
// Both are lower-is-better and +infinity outside their domain.
ValleyWalkResult WalkOffsetValley(const std::function<double(const MotionParameters&)>& fit_cost,
                                  const std::function<double(const MotionParameters&)>& judge_cost,
                                  const MotionParameters& start,
                                  const ValleyWalkOptions& options = {});

// The walk as the online calibration runs it, after the basin vote, from the chosen point: the
// bias fitted on the fine measure plus the search space's bias prior (centred at
// `bias_centre_rad_s`), the points judged by `judge`, each point's bias started from its
// neighbour's moved by −α per ms (α the log's mean angular acceleration over the exposure).
struct CalibrationValleyOptions {
  bool enabled = true;  // needs both the offset and the bias calibrated
  // The walk's move is kept only where the autocorrelation cue is not worse there (the sparsity
  // judge alone was confidently wrong on one photo in 24: docs/calibration.md, "Valley walk").
  bool gate = true;
  int judge_patches = 24;  // the sparsity judge's patches (also the log-bias offset scan's)
  ValleyWalkOptions walk;  // its bias_per_ms is set from the log

  void Validate() const;
};

struct CalibrationValleyResult {
  MotionParameters parameters;  // the start where the walk did not move (or its gate refused)
  double shift_ms = 0;          // how far it moved the offset
  std::vector<ValleyWalkResult::Point> profile;
};

// The valley's slope at `offset_ns`: the bias change per ms of offset that keeps the kernels'
// linear drift, −α (rad/s per ms; α the log's mean angular acceleration over the exposure).
Eigen::Vector3d ValleyBiasPerMs(const ImuLog& log, const Exposure& exposure, int64_t offset_ns);

CalibrationValleyResult WalkCalibrationValley(
    const CountedObjective& fine, const CountedObjective& judge,
    const CountedObjective& autocorrelation, const SearchSpace& space,
    const Eigen::Vector3d& bias_centre_rad_s, const ImuLog& log, const Exposure& exposure,
    const MotionParameters& start, const CalibrationValleyOptions& options);

}  // namespace unshake
