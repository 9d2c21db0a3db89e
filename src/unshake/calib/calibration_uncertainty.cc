#include "unshake/calib/calibration_uncertainty.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "unshake/kernel/trajectory.h"
#include "unshake/util/errors.h"

namespace unshake {

void CalibrationUncertaintyOptions::Validate() const {
  Require(z > 0 && std::isfinite(z), "uncertainty z must be positive");
  Require(offset_first_step_ms > 0 && std::isfinite(offset_first_step_ms),
          "uncertainty offset_first_step_ms must be positive");
  Require(bias_first_step_rad_s > 0 && std::isfinite(bias_first_step_rad_s),
          "uncertainty bias_first_step_rad_s must be positive");
  Require(growth > 1 && growth <= 4, "uncertainty growth must be in (1, 4]");
  Require(min_kernel_change_px >= 0 && std::isfinite(min_kernel_change_px),
          "uncertainty min_kernel_change_px must not be negative");
  Require(confidence_error_ms > 0 && std::isfinite(confidence_error_ms),
          "uncertainty confidence_error_ms must be positive");
}

double CostExcessStatistic(const std::vector<double>& at, const std::vector<double>& at_minimum) {
  const std::size_t n = std::min(at.size(), at_minimum.size());
  if (n == 0) return std::numeric_limits<double>::infinity();
  std::vector<double> excess(n);
  double mean = 0;
  for (std::size_t i = 0; i < n; ++i) {
    excess[i] = at[i] - at_minimum[i];
    if (!std::isfinite(excess[i])) return std::numeric_limits<double>::infinity();
    mean += excess[i] / n;
  }
  if (mean <= 0) return 0;
  double ss = 0;
  for (double e : excess) ss += (e - mean) * (e - mean);
  if (n < 2 || ss <= 0) return std::numeric_limits<double>::infinity();
  return mean / std::sqrt(ss / (n - 1) / n);
}

ProfileSide ProfileHalfWidth(const std::function<std::vector<double>(double)>& patch_costs,
                             const std::vector<double>& at_minimum, double first_step,
                             double growth, double limit, double z) {
  ProfileSide side;
  side.half_width = std::max(0.0, limit);
  double d_prev = 0, r_prev = 0;
  for (double d = first_step; d_prev < limit; d *= growth) {
    const double at = std::min(d, limit);
    const std::vector<double> costs = patch_costs(at);
    ++side.evaluations;
    bool finite = !costs.empty();
    for (double c : costs) finite = finite && std::isfinite(c);
    if (!finite) {  // the log stops covering the exposure: nothing beyond is seen
      side.half_width = d_prev;
      return side;
    }
    const double r = std::max(0.0, CostExcessStatistic(costs, at_minimum));
    if (r >= z) {
      side.bounded = true;
      side.half_width =
          std::isfinite(r) ? d_prev + (z - r_prev) / (r - r_prev) * (at - d_prev) : at;
      return side;
    }
    d_prev = at;
    r_prev = r;
  }
  return side;
}

double KernelChangePx(const ImuLog& log, const Camera& camera, const Exposure& exposure,
                      const MotionParameters& a, const MotionParameters& b) {
  Exposure ea = exposure, eb = exposure;
  const std::optional<CameraMotion> ma = MotionForParameters(log, ea, a);
  const std::optional<CameraMotion> mb = MotionForParameters(log, eb, b);
  if (!ma || !mb) return 0;
  double change = 0;
  for (double fy : {0.1, 0.5, 0.9}) {
    for (double fx : {0.1, 0.5, 0.9}) {
      const Eigen::Vector2d q(fx * (camera.width - 1), fy * (camera.height - 1));
      const Trajectory ta = PixelTrajectory(*ma, camera, ea, q, 32);
      const Trajectory tb = PixelTrajectory(*mb, camera, eb, q, 32);
      for (std::size_t j = 0; j < ta.displacement_px.size() && j < tb.displacement_px.size(); ++j)
        change = std::max(change, (ta.displacement_px[j] - tb.displacement_px[j]).norm());
    }
  }
  return change;
}

namespace {

// The patch costs on the fine measure, +infinity outside the search space's bounds.
std::vector<double> BoundedPatchCosts(const CountedObjective& fine, const SearchSpace& space,
                                      const MotionParameters& p) {
  if (!space.BiasWithinBound(p) || !space.OffsetWithinRange(p))
    return std::vector<double>(1, std::numeric_limits<double>::infinity());
  return fine.PatchCosts(p);
}

// The offset at distance d (ms) on side s (±1), the bias moving along the valley with it.
MotionParameters OffsetProfilePoint(const SearchSpace& space, const MotionParameters& estimate,
                                    const Eigen::Vector3d& bias_per_ms, double s, double d_ms) {
  MotionParameters p = estimate;
  p.time_offset_ns += std::llround(s * d_ms * 1e6);
  if (space.fit_bias) p.gyro_bias_rad_s += bias_per_ms * (s * d_ms);
  return p;
}

// Both sides of the offset's profile, and the kernel change at the wider one's end.
void MeasureOffset(const CountedObjective& fine, const SearchSpace& space, const ImuLog& log,
                   const Camera& camera, const Exposure& exposure, const MotionParameters& estimate,
                   const std::vector<double>& at_minimum, const Eigen::Vector3d& bias_per_ms,
                   const CalibrationUncertaintyOptions& options, CalibrationUncertainty* u) {
  const double from_given_ms = (estimate.time_offset_ns - space.given.time_offset_ns) * 1e-6;
  const double toward_given = from_given_ms > 0 ? -1 : 1;
  const double range_ms = space.offset_range_ns * 1e-6;
  u->time_offset_bounded = true;
  for (double s : {-1.0, 1.0}) {
    const double limit = std::max(0.0, range_ms - s * from_given_ms);
    const ProfileSide side = ProfileHalfWidth(
        [&](double d) {
          return BoundedPatchCosts(fine, space,
                                   OffsetProfilePoint(space, estimate, bias_per_ms, s, d));
        },
        at_minimum, options.offset_first_step_ms, options.growth, limit, options.z);
    u->evaluations += side.evaluations;
    u->time_offset_bounded = u->time_offset_bounded && side.bounded;
    if (s == toward_given) u->time_offset_toward_given_ms = side.half_width;
    if (side.half_width >= u->time_offset_ms) {
      u->time_offset_ms = side.half_width;
      u->time_offset_kernel_change_px =
          KernelChangePx(log, camera, exposure, estimate,
                         OffsetProfilePoint(space, estimate, bias_per_ms, s, side.half_width));
    }
  }
}

// Each bias axis's profile at the estimated offset, both sides.
void MeasureBias(const CountedObjective& fine, const SearchSpace& space,
                 const MotionParameters& estimate, const std::vector<double>& at_minimum,
                 const CalibrationUncertaintyOptions& options, CalibrationUncertainty* u) {
  for (int a = 0; a < 3; ++a) {
    const double from_given = estimate.gyro_bias_rad_s[a] - space.given.gyro_bias_rad_s[a];
    for (double s : {-1.0, 1.0}) {
      const double limit = std::max(0.0, space.max_bias_rad_s - s * from_given);
      const ProfileSide side = ProfileHalfWidth(
          [&](double d) {
            MotionParameters p = estimate;
            p.gyro_bias_rad_s[a] += s * d;
            return BoundedPatchCosts(fine, space, p);
          },
          at_minimum, options.bias_first_step_rad_s, options.growth, limit, options.z);
      u->evaluations += side.evaluations;
      u->gyro_bias_rad_s[a] = std::max(u->gyro_bias_rad_s[a], side.half_width);
    }
    u->gyro_bias_drift_px[a] = space.DriftPx(Eigen::Vector3d::Unit(a) * u->gyro_bias_rad_s[a]);
  }
}

}  // namespace

CalibrationUncertainty MeasureUncertainty(const CountedObjective& fine, const SearchSpace& space,
                                          const ImuLog& log, const Camera& camera,
                                          const Exposure& exposure,
                                          const MotionParameters& estimate,
                                          const Eigen::Vector3d& bias_per_ms,
                                          const CalibrationUncertaintyOptions& options) {
  CalibrationUncertainty u;
  const std::vector<double> at_minimum = fine.PatchCosts(estimate);
  ++u.evaluations;
  u.measured = true;
  if (space.fit_offset) {
    MeasureOffset(fine, space, log, camera, exposure, estimate, at_minimum, bias_per_ms, options,
                  &u);
    // Where a side ends at the search space's bound, the half-width there is a lower bound and
    // the confidence an upper one (0 where nothing around the estimate could be evaluated).
    const double sigma_ms = u.time_offset_ms / 2;
    u.confidence =
        sigma_ms <= 0 ? 0.0 : std::erf(options.confidence_error_ms / (sigma_ms * std::sqrt(2.0)));
  }
  if (space.fit_bias) MeasureBias(fine, space, estimate, at_minimum, options, &u);
  u.given_excess = CostExcessStatistic(fine.PatchCosts(space.given), at_minimum);
  MotionParameters given_bias = estimate;
  given_bias.gyro_bias_rad_s = space.given.gyro_bias_rad_s;
  u.given_bias_excess = CostExcessStatistic(fine.PatchCosts(given_bias), at_minimum);
  u.evaluations += 2;
  return u;
}

namespace {

std::string Format(const char* format, double a, double b) {
  char text[160];
  std::snprintf(text, sizeof text, format, a, b);
  return text;
}

// Where the kept reasons below do not hold, "applied".
ParameterDecision KeptOrApplied(bool within, double within_value, double within_bound,
                                const char* unit, double excess, double change_px,
                                const CalibrationUncertaintyOptions& options) {
  if (within) {
    return {false, Format("kept given: within the estimate's uncertainty (%.3g of %.3g ",
                          within_value, within_bound) +
                       unit + ")"};
  }
  if (excess < options.z) {
    return {false, Format("kept given: the photo cannot tell it from the estimate (excess %.2f "
                          "standard errors < %.2f)",
                          excess, options.z)};
  }
  if (change_px < options.min_kernel_change_px) {
    return {false, Format("kept given: the estimate changes the kernels by %.2f px (< %.2f)",
                          change_px, options.min_kernel_change_px)};
  }
  return {true, "applied"};
}

}  // namespace

ParameterDecisions DecideParameters(const SearchSpace& space, const MotionParameters& estimate,
                                    const CalibrationUncertainty& uncertainty,
                                    const CalibrationUncertaintyOptions& options) {
  ParameterDecisions d;
  const ParameterDecision not_calibrated{false, "not calibrated"};
  d.time_offset = not_calibrated;
  d.gyro_bias = not_calibrated;
  if (space.fit_offset) {
    const double from_given_ms =
        std::fabs((estimate.time_offset_ns - space.given.time_offset_ns) * 1e-6);
    d.time_offset =
        KeptOrApplied(from_given_ms <= uncertainty.time_offset_toward_given_ms, from_given_ms,
                      uncertainty.time_offset_toward_given_ms, "ms", uncertainty.given_excess,
                      uncertainty.estimate_change_px, options);
  }
  if (space.fit_bias && space.fit_offset) {
    d.gyro_bias =
        d.time_offset.applied
            ? ParameterDecision{true, "applied with the offset"}
            : ParameterDecision{false, "kept given: fitted with the offset, which was kept"};
  } else if (space.fit_bias) {
    // Its own test only: no kernel-change threshold (see the header).
    d.gyro_bias = KeptOrApplied(false, 0, 0, "", uncertainty.given_bias_excess,
                                std::numeric_limits<double>::infinity(), options);
  }
  return d;
}

MotionParameters ApplyDecisions(const SearchSpace& space, const MotionParameters& estimate,
                                const ParameterDecisions& decisions) {
  MotionParameters p = estimate;
  if (!decisions.time_offset.applied) p.time_offset_ns = space.given.time_offset_ns;
  if (!decisions.gyro_bias.applied) p.gyro_bias_rad_s = space.given.gyro_bias_rad_s;
  return p;
}

}  // namespace unshake
