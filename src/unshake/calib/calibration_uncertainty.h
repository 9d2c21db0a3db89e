// What the photo determines of the calibrated parameters: an uncertainty per parameter from the
// width of the fine cost's basin, measured against the cost's own noise, the kernel change it
// implies, and the rule that keeps the given value of a parameter the photo does not determine.
//
// The noise is the patches' disagreement. At a profile point p near the chosen minimum m, patch i
// costs Δᵢ = cᵢ(p) − cᵢ(m) more; p is told apart from m where the mean excess is more than
// `z` standard errors of it (a paired t statistic over the patches, mean(Δ)/(sd(Δ)/√n)). The
// uncertainty is where that statistic crosses z, walking away from m in growing steps. For
// patches whose costs are parabolas a·(p − mᵢ)² around their own minima mᵢ, the statistic is
// |p − m̄|·√n/(2·sd(mᵢ)), so the half-width is 2·z·sd(mᵢ)/√n: with z = 1, twice the standard
// error of the patches' minima (docs/calibration.md, "Uncertainty and the apply rule").
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "unshake/calib/calibration_objectives.h"
#include "unshake/calib/search_space.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"

namespace unshake {

struct CalibrationUncertaintyOptions {
  // A profile point is told apart from the minimum where its patches' mean cost excess is more
  // than this many standard errors of that mean. On the validation cases the given values are
  // 1.2-15 standard errors worse than a good estimate: 2 would keep a 0.56 ms estimate (-13 dB).
  double z = 1.0;
  // The profiles walk away from the minimum in steps that grow by `growth` from the first one,
  // up to the search space's bounds.
  double offset_first_step_ms = 0.5;
  double bias_first_step_rad_s = 0.001;
  double growth = 1.5;
  // The given value is kept where applying the estimate changes the kernels by less than this
  // (px at full resolution): what the photo cannot resolve.
  double min_kernel_change_px = 0.5;
  // `confidence` = P(|offset error| <= this) for an error N(0, (uncertainty / 2)²).
  double confidence_error_ms = 2.0;
  // false: the uncertainty and the rule's decisions are measured and reported, and the estimate
  // applied as it is (for measuring the rule).
  bool apply_rule = true;

  void Validate() const;
};

// The paired statistic mean(Δ)/(sd(Δ)/√n), Δᵢ = at[i] − at_minimum[i]: +infinity where some cost
// is not finite or the patches agree exactly on a positive excess, 0 where there is no excess.
double CostExcessStatistic(const std::vector<double>& at, const std::vector<double>& at_minimum);

// One side of a profile: `patch_costs(d)` is the patches' costs at distance d >= 0 from the
// minimum (whose costs are `at_minimum`). Walks d = first_step·growthᵏ up to `limit` and returns
// where the statistic first crosses z (interpolated linearly between the steps); `bounded` false
// where it never does: then `limit`, or the last step whose costs were finite.
struct ProfileSide {
  double half_width = 0;
  bool bounded = false;
  int evaluations = 0;
};
ProfileSide ProfileHalfWidth(const std::function<std::vector<double>(double)>& patch_costs,
                             const std::vector<double>& at_minimum, double first_step,
                             double growth, double limit, double z);

struct CalibrationUncertainty {
  bool measured = false;
  // The offset's half-width (ms; the wider side), the bias moving along the offset-bias valley
  // with it; false where a side reaches the search space's bound untold apart.
  double time_offset_ms = 0;
  bool time_offset_bounded = false;
  double time_offset_toward_given_ms = 0;   // the half-width on the given value's side
  double time_offset_kernel_change_px = 0;  // the kernels at estimate ± the half-width
  // Per axis at the estimated offset (rad/s), and the kernel drift each implies (px).
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_drift_px = Eigen::Vector3d::Zero();
  double confidence = 0;  // P(|offset error| <= confidence_error_ms), from time_offset_ms
  // CostExcessStatistic of the given values (offset and bias), and of the estimate with the
  // given bias: below z, the photo cannot tell them from the estimate.
  double given_excess = 0, given_bias_excess = 0;
  // The kernel change (px) of applying the whole estimate, and of its bias alone (at the
  // estimated offset): set by the caller, DecideParameters reads them.
  double estimate_change_px = 0, bias_change_px = 0;
  int evaluations = 0;
};

// The uncertainty around `estimate` on the fine measure's patches; `bias_per_ms` is the valley's
// slope (calib/valley_walk.h, ValleyBiasPerMs).
CalibrationUncertainty MeasureUncertainty(const CountedObjective& fine, const SearchSpace& space,
                                          const ImuLog& log, const Camera& camera,
                                          const Exposure& exposure,
                                          const MotionParameters& estimate,
                                          const Eigen::Vector3d& bias_per_ms,
                                          const CalibrationUncertaintyOptions& options);

// The largest displacement difference (px, full resolution) between the kernels of `a` and `b`
// over a 3×3 grid of the frame; 0 where the log does not cover either.
double KernelChangePx(const ImuLog& log, const Camera& camera, const Exposure& exposure,
                      const MotionParameters& a, const MotionParameters& b);

// What the apply rule decided for one parameter, and why (the report's words).
struct ParameterDecision {
  bool applied = false;
  std::string why;
};
struct ParameterDecisions {
  ParameterDecision time_offset;
  ParameterDecision gyro_bias;  // the 3-vector
  bool any_applied() const { return time_offset.applied || gyro_bias.applied; }
};

// The offset keeps its given value where that lies within the estimate's uncertainty, where the
// photo cannot tell the given values from the estimate (given_excess < z), or where applying the
// estimate changes the kernels by less than min_kernel_change_px (estimate_change_px). The bias
// follows the offset's decision (it was fitted along the valley with the offset, and the
// search's bias prior already keeps what the photo does not see of it near the given value: a
// rule of its own, kept given below 0.5 px of kernel change or 1 standard error of excess, cost
// 0.1-2.5 dB where it fired; docs/calibration.md, "Uncertainty"). Calibrated alone, the bias is
// kept where the photo cannot tell the given bias from the estimate (given_bias_excess < z).
ParameterDecisions DecideParameters(const SearchSpace& space, const MotionParameters& estimate,
                                    const CalibrationUncertainty& uncertainty,
                                    const CalibrationUncertaintyOptions& options);

// The estimate with every kept parameter set back to its given value.
MotionParameters ApplyDecisions(const SearchSpace& space, const MotionParameters& estimate,
                                const ParameterDecisions& decisions);

}  // namespace unshake
