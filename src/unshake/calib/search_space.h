// What the online calibration may vary, within which bounds, and what a bias change costs: one
// value that every search step reads (calib/online_calibration.h).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>

#include "unshake/calib/blur_objective.h"
#include "unshake/sensor/camera.h"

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

struct SearchSpaceOptions {
  // The offset is searched over given ± range (clipped to where the log covers the exposure).
  int64_t offset_range_ns = 150'000'000;
  // Coarse grid step; 0 = from the exposure (duration / 8, within 1..4 ms).
  int64_t coarse_step_ns = 0;
  double max_bias_rad_s = 0.2;  // per component, around the given bias
  // A Gaussian prior on the bias change, in the units it is observable in: cost +=
  // bias_prior * drift², drift = the kernel drift (px) the change causes over the exposure at the
  // frame corner. Keeps an unobservable bias at its given value.
  double bias_prior = 0.002;
  double max_readout_change = 0.5;  // readout searched within ± this fraction (or ±20 ms if 0)

  void Validate() const;
};

struct SearchSpace {
  MotionParameters given;  // the values the photo came with; the bounds are around them
  bool fit_offset = false, fit_bias = false, fit_readout = false;
  int64_t offset_range_ns = 0;  // offsets searched: given ± this (0 where not calibrated)
  int64_t step_ns = 0;          // the coarse grid's step
  double max_bias_rad_s = 0;    // per component, around the given bias
  // cost += bias_prior · drift², drift = DriftPx(the bias change from the prior's centre).
  double bias_prior = 0;
  double readout_reach_ms = 0;  // the readout searched within given ± this
  // For DriftPx: the exposure with its readout (s), the focal lengths and the corner's radius.
  double exposure_s = 0, fx = 0, fy = 0, corner_px = 0;

  // The kernel drift (px at the frame corner, over the exposure) of a bias change: what the
  // image can see of it.
  double DriftPx(const Eigen::Vector3d& db) const {
    return exposure_s * (std::hypot(fx * db.y(), fy * db.x()) + std::fabs(db.z()) * corner_px);
  }
  // The Gaussian prior on the bias change from `centre`, in those units. Inline, as the searches'
  // own lambdas were: the compiler fuses `cost + prior` into one multiply-add there, and the
  // results stay bit-identical to theirs.
  double BiasPriorCost(const MotionParameters& p, const Eigen::Vector3d& centre) const {
    const double drift = DriftPx(p.gyro_bias_rad_s - centre);
    return bias_prior * drift * drift;
  }
  // Each bound; a NaN passes them as it did the searches' own checks.
  bool BiasWithinBound(const MotionParameters& p) const;
  bool OffsetWithinRange(const MotionParameters& p) const;  // given ± (range + one step)
  bool ReadoutWithinReach(const MotionParameters& p) const;
};

SearchSpace MakeSearchSpace(const Camera& camera, const Exposure& exposure,
                            const Eigen::Vector3d& given_bias_rad_s,
                            const CalibrationTargets& targets, const SearchSpaceOptions& options);

}  // namespace unshake
